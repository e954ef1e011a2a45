"""Time-signal and spectrum figures (the analogues of the paper's Figs. 8 and 10)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import xarray as xr

from ..indicators.fe2 import amplitude_spectrum


def plot_signal(
    ds: xr.Dataset,
    path,
    channel: str | None = None,
    window_s: float = 0.05,
    max_freq_hz: float = 10000.0,
    reference: xr.Dataset | None = None,
) -> None:
    """Time signal over ``window_s`` (top) and amplitude spectrum to ``max_freq_hz`` (bottom) of one
    channel (default: the first, the paper's Fig. 8 channel); ``reference`` is drawn beside it."""
    channel = channel or str(ds.channel.values[0])
    fs = float(ds.attrs["fs_hz"])
    units = ds.acceleration.attrs.get("units", "")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5))
    sets = [(ds, "signal")] + ([(reference, "reference")] if reference is not None else [])
    for k, (d, label) in enumerate(sets):
        x = d.acceleration.sel(channel=channel).values.astype(float)
        n = min(x.size, int(round(window_s * fs)))
        top.plot(d.time.values[:n], x[:n], lw=0.8, color=f"C{k}", label=label)
        f, a = amplitude_spectrum(x, fs)
        sel = f <= max_freq_hz
        bottom.plot(f[sel], a[sel], lw=0.8, color=f"C{k}", label=label)
    top.set_xlabel("time (s)")
    top.set_ylabel(f"acceleration ({units})")
    top.set_title(
        f"{channel}: {ds.attrs.get('input_speed_rpm')} rpm, "
        f"{ds.attrs.get('input_torque_nm')} N m, wear {ds.attrs.get('wear_severity')}"
    )
    bottom.set_xlabel("frequency (Hz)")
    bottom.set_ylabel(f"amplitude ({units})")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        if reference is not None:
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_record(ds: xr.Dataset, path, channel: str | None = None, window_s: float = 0.05,
                max_freq_hz: float | None = None) -> None:
    """One record at a glance: the channel and the tachometer over ``window_s`` (top left), the
    amplitude spectrum in dB re its peak (top right), the spectrogram (bottom left) and the speed
    measured from the tachometer's pulse intervals (bottom right)."""
    import numpy as np
    from scipy.signal import spectrogram

    channel = channel or str(ds.channel.values[0])
    fs = float(ds.attrs["fs_hz"])
    fmax = max_freq_hz or fs / 2
    units = ds.acceleration.attrs.get("units", "")
    x = ds.acceleration.sel(channel=channel).values.astype(float)
    t = ds.time.values
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    (ax_t, ax_f), (ax_s, ax_w) = axes
    n = min(x.size, int(round(window_s * fs)))
    ax_t.plot(t[:n], x[:n], lw=0.8, color="C0")
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel(f"acceleration ({units})")
    has_tacho = "tachometer" in ds and ds.sizes.get("tacho", 0) > 0
    if has_tacho:
        twin = ax_t.twinx()
        twin.plot(t[:n], ds.tachometer.values[0, :n], lw=0.8, color="C3")
        twin.set_ylabel(f"{ds.tacho.values[0]} (V)", color="C3")
    f, a = amplitude_spectrum(x, fs)
    sel = (f <= fmax) & (f > 0)
    db = 20 * np.log10(np.maximum(a[sel], 1e-300) / max(a[sel].max(), 1e-300))
    ax_f.plot(f[sel], np.maximum(db, -140), lw=0.7)
    ax_f.set_ylim(max(db.min(), -140) - 5, 5)
    ax_f.set_xlabel("frequency (Hz)")
    ax_f.set_ylabel("amplitude (dB re peak)")
    nper = int(2 ** np.ceil(np.log2(max(fs / 20, 64))))  # ~50 ms windows
    nper = min(nper, x.size)
    fs_, ts_, sxx = spectrogram(x, fs, nperseg=nper, noverlap=nper // 2, scaling="spectrum")
    keep = fs_ <= fmax
    level = 10 * np.log10(np.maximum(sxx[keep], 1e-300) / max(sxx[keep].max(), 1e-300))
    mesh = ax_s.pcolormesh(ts_, fs_[keep], np.maximum(level, -100), shading="auto",
                           cmap="viridis")
    fig.colorbar(mesh, ax=ax_s, label="dB re peak")
    ax_s.set_xlabel("time (s)")
    ax_s.set_ylabel("frequency (Hz)")
    if has_tacho:
        from ..indicators.order_tracking import pulse_times

        edges = pulse_times(ds.tachometer.values[0].astype(float), fs)
        ppr = int(ds.pulses_per_rev.values[0]) if "pulses_per_rev" in ds else 1
        rpm = 60.0 / (np.diff(edges) * ppr)
        ax_w.plot(0.5 * (edges[1:] + edges[:-1]), rpm, ".-", ms=2, lw=0.6)
        ax_w.set_ylabel(f"{ds.tacho_shaft.values[0] if 'tacho_shaft' in ds else ''} speed "
                        "from the tachometer (rpm)")
    else:
        ax_w.text(0.5, 0.5, "no tachometer", ha="center", transform=ax_w.transAxes)
    ax_w.set_xlabel("time (s)")
    fig.suptitle(
        f"{channel}: {ds.attrs.get('input_speed_rpm')} rpm, {ds.attrs.get('input_torque_nm')} N m, "
        f"wear {ds.attrs.get('wear_severity')}"
    )
    for ax in (ax_t, ax_f, ax_w):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
