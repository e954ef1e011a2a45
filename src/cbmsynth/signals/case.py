"""A simulation case: one operating condition, fault state and measurement set-up."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..config.loader import parse_model
from .profile import OperatingProfile, min_speed_bound, speed_history
from .tachometer import Tachometer

#: samples per channel and record: 2**24 = 655 s at 25.6 kHz, 64 MiB of float32 per channel
MAX_SAMPLES = 2**24


class SignalSettings(BaseModel):
    """Sampling and measurement settings (defaults: 25.6 kHz, 1 s, no noise, the config's channels)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    fs_hz: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 25600.0
    duration_s: Annotated[float, Field(gt=0, le=60, allow_inf_nan=False)] = 1.0
    channels: tuple[str, ...] | None = None
    noise_g: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0
    snr_db: Annotated[float, Field(allow_inf_nan=False)] | None = None
    units: Annotated[str, Field(pattern="^(m/s\\^2|g)$")] = "m/s^2"
    tachometers: tuple[Tachometer, ...] = (Tachometer(),)

    @model_validator(mode="after")
    def _one_noise(self):
        if self.snr_db is not None and self.noise_g > 0:
            raise ValueError("give noise_g or snr_db, not both")
        if self.n_samples < 2:
            raise ValueError("fs_hz * duration_s must give at least 2 samples")
        names = [t.name for t in self.tachometers]
        if len(set(names)) != len(names):
            raise ValueError(f"tachometer names must differ, got {names}")
        if self.n_samples > MAX_SAMPLES:
            raise ValueError(
                f"fs_hz * duration_s gives {self.n_samples} samples per channel, "
                f"more than the {MAX_SAMPLES} supported"
            )
        return self

    @property
    def n_samples(self) -> int:
        return int(math.floor(self.fs_hz * self.duration_s + 1e-9))


class Case(BaseModel):
    """One simulation case.

    Attributes
    ----------
    input_speed_rpm : float
        Input (shaft A) speed, rpm, > 0.
    input_torque_nm : float
        Input torque, N m, >= 0; mesh-load amplitudes scale with it.
    n_planets : int
        Planet count of the model.
    wear_severity : float
        0 normal, 1 the paper's worn pattern; up to the config's ``max_wear_severity``.
    seed : int
        Seeds the measurement noise (per channel), the random speed fluctuation and the trigger
        jitter (separate streams).
    profile : OperatingProfile
        Speed and torque variation within the record (default constant).
    signal : SignalSettings
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    input_speed_rpm: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 6060.0
    input_torque_nm: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 350.1
    n_planets: Annotated[int, Field(ge=1)] = 4
    wear_severity: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0
    seed: Annotated[int, Field(ge=0)] = 0
    profile: OperatingProfile = OperatingProfile()
    signal: SignalSettings = SignalSettings()

    @model_validator(mode="after")
    def _speed_stays_positive(self):
        history = self.speed_history()
        if min_speed_bound(history) > 0:
            return self
        t = np.arange(self.signal.n_samples) / self.signal.fs_hz
        low = float(history.speed(t).min())
        if low <= 0:
            raise ValueError(
                f"the speed profile takes the input speed to {low * 60 / (2 * np.pi):.4g} rpm; "
                "it must stay above 0 (lower profile.speed_fluctuation_pct)"
            )
        return self

    def speed_history(self):
        """The input speed w(t) of the record (:class:`~cbmsynth.signals.profile.SpeedHistory`)."""
        return speed_history(
            self.input_speed_rpm, self.profile, self.signal.duration_s, self.seed
        )

    @classmethod
    def from_dict(cls, data: dict) -> Case:
        """Validated case from plain values; InputError naming the field."""
        return parse_model(cls, data, "case")

    def with_(self, **changes) -> Case:
        """A copy with some fields changed, validated again."""
        return Case.from_dict({**self.model_dump(), **changes})
