"""Command-line interface: a thin click layer over the library (every command has a Python twin).

User errors (:class:`cbmsynth.errors.InputError`) print one line and exit with code 2.
"""

from __future__ import annotations

import errno
import functools
import json
import math
import os
import stat
import sys
import tempfile
from pathlib import Path

import click
import numpy as np

from .errors import InputError
from .sweep.builtin import names as builtin_sweeps

CONFIG_HELP = "built-in config name or path to a TOML file"
#: the sweep names ship with the package (sweep/builtin/): listed without importing the engine
SPEC_HELP = f"built-in sweep ({', '.join(builtin_sweeps())}) or path to a spec TOML file"


#: OS errors that are the user's to fix (a path, a permission, a full disk): one line, exit 2
_USER_ERRNOS = {
    errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EDQUOT, errno.ENAMETOOLONG,
    errno.ELOOP, errno.ENOTDIR, errno.EISDIR, errno.ENOENT, errno.EEXIST, errno.EFBIG,
}


#: library parameters whose CLI option has another name
_OPTION_NAMES = {"speed_rpm": "speed", "torque_nm": "torque", "n_planets": "planets"}


def _as_option(err: InputError) -> InputError:
    """The error with its field named as the running command's option: the library names its
    own parameters (``catalog``, ``batch_size``), the user typed ``--catalog``, ``--batch-size``."""
    ctx = click.get_current_context(silent=True)
    if ctx is None or not err.field:
        return err
    name = _OPTION_NAMES.get(err.field, err.field)
    for param in ctx.command.params:
        if isinstance(param, click.Option) and param.name == name:
            return InputError(max(param.opts, key=len), err.message, err.value)
    return err


def _user_errors(func):
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except InputError as err:
            click.echo(f"error: {_one_line(str(_as_option(err)))}", err=True)
            sys.exit(2)
        except OSError as err:
            # a path the checks below could not foresee (a read-only mount, a full disk): the
            # user's to fix, so one line; any other OSError is a bug and keeps its traceback
            if err.errno not in _USER_ERRNOS and err.filename is None:
                raise
            where = f"{_shown(err.filename)}: " if err.filename is not None else ""
            click.echo(f"error: {where}{err.strerror or err.__class__.__name__}", err=True)
            sys.exit(2)

    return wrapper


def _one_line(text: str) -> str:
    return " ".join(text.split()) if "\n" in text or "\r" in text else text


def _shown(value, limit: int = 200) -> str:
    text = str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _Finite(click.FloatRange):
    """A float option that refuses nan and inf (click's float and FloatRange accept both)."""

    name = "float"

    def _describe_range(self) -> str:
        return "" if self.min is None and self.max is None else super()._describe_range()

    def convert(self, value, param, ctx):
        rv = super().convert(value, param, ctx)
        if not math.isfinite(rv):
            self.fail(f"{value!r} is not a finite number.", param, ctx)
        return rv


FINITE = _Finite()
#: local-cluster workers: more processes than 4 per core only contend (and each holds a model)
MAX_WORKERS = min(256, 4 * (os.cpu_count() or 1))
workers_type = click.IntRange(min=1, max=MAX_WORKERS)


def _name_max(folder: str) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _check_path_text(option: str, path: str) -> None:
    if "\0" in path:
        raise InputError(option, "contains a NUL character", _shown(path))
    if len(os.fsencode(path)) > 4096:
        raise InputError(option, f"path of {len(path)} characters, too long", _shown(path))
    limit = _name_max(".")
    for part in Path(path).parts:
        if len(os.fsencode(part)) > limit:
            raise InputError(option, f"a path component longer than {limit} bytes", _shown(path))


def _check_folder(option: str, folder: Path, path: str) -> None:
    """``folder`` exists, is a folder (symlinks followed) and is writable."""
    try:
        info = os.stat(folder)
    except OSError as err:
        reason = {
            errno.ENOENT: f"folder {_shown(folder)} does not exist",
            errno.ENOTDIR: "a part of the path is a file, not a folder",
            errno.ELOOP: "the path runs into a symlink loop",
        }.get(err.errno, f"cannot use the folder: {err.strerror}")
        raise InputError(option, reason, _shown(path)) from None
    if not stat.S_ISDIR(info.st_mode):
        raise InputError(option, f"{_shown(folder)} is a file, not a folder", _shown(path))
    if not os.access(folder, os.W_OK):
        raise InputError(option, f"folder {_shown(folder)} is not writable", _shown(path))
    # os.access trusts the permission bits, which root passes everywhere, and a pseudo file
    # system (sysfs, procfs) refuses a new file all the same: create one and remove it, so the
    # refusal comes before the work, not after it
    try:
        fd, probe = tempfile.mkstemp(prefix=".cbmsynth-probe-", dir=folder)
    except OSError as err:
        raise InputError(option, f"cannot write: {err.strerror}", _shown(path)) from None
    os.close(fd)
    os.unlink(probe)


def _output_file(option: str, path: str | None) -> None:
    """Refuse an output file path that cannot be written, before any work is done."""
    if path is None:
        return
    _check_path_text(option, path)
    target = Path(path)
    try:
        if stat.S_ISLNK(os.lstat(target).st_mode):
            os.stat(target)  # a dangling link or a loop
    except FileNotFoundError:
        pass
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise InputError(option, "the path runs into a symlink loop", _shown(path)) from None
        if err.errno == errno.ENOTDIR:
            raise InputError(
                option, "a part of the path is a file, not a folder", _shown(path)
            ) from None
    _check_folder(option, target.parent if str(target.parent) else Path("."), path)


def _output_folder(option: str, path: str | None) -> None:
    """Refuse an output folder path that cannot be created or written (its missing parents are
    created by the command): the nearest existing ancestor must be a writable folder."""
    if path is None:
        return
    _check_path_text(option, path)
    target = Path(path).absolute()
    probe = target
    while True:
        try:
            os.stat(probe)
            break
        except FileNotFoundError:
            if probe.parent == probe:
                break
            probe = probe.parent
        except OSError as err:
            if err.errno == errno.ENOTDIR:
                raise InputError(
                    option, "a part of the path is a file, not a folder", _shown(path)
                ) from None
            if err.errno == errno.ELOOP:
                raise InputError(
                    option, "the path runs into a symlink loop", _shown(path)
                ) from None
            raise InputError(option, f"cannot use the path: {err.strerror}", _shown(path)) from None
    if probe == target and not target.is_dir():
        raise InputError(option, "is a file, not a folder", _shown(path))
    _check_folder(option, probe, path)


def _catalog_location(option: str, url: str | None, output: bool = False) -> None:
    """An fsspec URL must name a known protocol whose package is installed; a local catalog
    path must be a sensible path, and one to write (``output``) a folder that can be created."""
    if url is None:
        return
    if "://" not in url:
        if output:
            _output_folder(option, url)
        else:
            _check_path_text(option, url)
        return
    import fsspec

    for part in url.split("::"):
        protocol = part.split("://", 1)[0] if "://" in part else part
        if protocol in ("", "file", "local"):
            continue
        try:
            fsspec.get_filesystem_class(protocol)
        except ImportError as err:
            raise InputError(
                option, f"protocol {protocol!r} needs a package that is not installed: "
                f"{_one_line(str(err))}", _shown(url)
            ) from None
        except ValueError:
            raise InputError(option, f"unknown protocol {protocol!r}", _shown(url)) from None


_SCHEDULER_SCHEMES = ("tcp://", "tls://", "ws://", "wss://")


def _scheduler_address(scheduler: str | None) -> None:
    """A tcp:// address that accepts a connection, or a Dask scheduler file (JSON with its
    address) whose scheduler does: fail fast instead of dask's 30 s connect timeout."""
    if scheduler is None or scheduler.startswith("inproc://"):
        return
    address = scheduler
    if not scheduler.startswith(_SCHEDULER_SCHEMES):
        path = Path(scheduler)
        try:
            info = os.stat(path)
        except OSError:
            raise InputError(
                "--scheduler", "is neither a tcp:// address nor a scheduler file", _shown(scheduler)
            ) from None
        data = None
        if stat.S_ISREG(info.st_mode) and info.st_size < 2**20:
            try:
                data = json.loads(path.read_text())
            except (OSError, UnicodeDecodeError, ValueError):
                data = None
        if not isinstance(data, dict) or not isinstance(data.get("address"), str):
            raise InputError(
                "--scheduler", "not a Dask scheduler file (JSON with an 'address')",
                _shown(scheduler),
            )
        address = data["address"]
        if not address.startswith(_SCHEDULER_SCHEMES):
            return  # inproc or another transport: left to dask
    import socket
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(address)
        host, port = parts.hostname, parts.port or 8786
    except ValueError:
        host = port = None
    if not host:
        raise InputError("--scheduler", "expected tcp://HOST:PORT", _shown(address))
    try:
        socket.create_connection((host, port), timeout=5).close()
    except OSError as err:
        reason = err.strerror or ("timed out" if isinstance(err, TimeoutError) else str(err))
        raise InputError(
            "--scheduler", f"no scheduler answers at {host}:{port} ({reason})", _shown(scheduler)
        ) from None


def _signal_file(option: str, path: str | None) -> None:
    """A signal file to read is a regular file (.nc) or a folder (.zarr): a FIFO or a device would
    block the reader or never end."""
    if path is None:
        return
    _check_path_text(option, path)
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return  # missing: the reader says so
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        raise InputError(option, "not a regular file (a pipe, socket or device?)", _shown(path))


def _where_text(where: str | None) -> str | None:
    if where is not None and not where.strip():
        raise InputError("--where", "empty expression (leave --where out to select every case)",
                         where)
    return where


def _model(config: str, planets: int | None):
    from . import build_model, load_config

    return build_model(load_config(config), n_planets=planets)


def _rpm(option: str, value: float) -> float:
    """A speed for the model-only commands (0 allowed: standstill), at most the Case's bound
    (1e308 rpm reached the eigensolver as inf)."""
    from .signals.case import MAX_SPEED_RPM

    if not 0 <= value <= MAX_SPEED_RPM:
        raise InputError(option, f"must be in [0, {MAX_SPEED_RPM:g}] rpm", value)
    return value


def _speed_range(text: str) -> np.ndarray:
    try:
        a, b, n = text.split(":")
        a, b, n = float(a), float(b), int(n)
    except (ValueError, OverflowError):
        raise InputError("--speeds", "expected A:B:N (rpm from, rpm to, count)", text) from None
    if not 2 <= n <= 1000 or not (np.isfinite(a) and np.isfinite(b)) or a < 0 or b <= a:
        raise InputError("--speeds", "need finite 0 <= A < B and 2 <= N <= 1000", text)
    _rpm("--speeds", b)
    return np.linspace(a, b, n)


config_option = click.option(
    "--config", "config", default="oh58c", show_default=True, help=CONFIG_HELP
)
planets_option = click.option(
    "--planets",
    type=click.IntRange(min=1),
    default=None,
    help="number of planets (default: the config's)",
)


class _OneLineErrors(click.Group):
    """Usage errors (bad option value, missing argument) as one line ``error: ...``, exit code 2,
    like the library's own InputErrors; ``--help`` shows the usage."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.Abort:
            click.echo("aborted", err=True)
            sys.exit(1)
        except click.ClickException as err:
            where = f" ({err.ctx.command_path})" if getattr(err, "ctx", None) else ""
            click.echo(f"error: {err.format_message()}{where}", err=True)
            sys.exit(err.exit_code)


@click.group(cls=_OneLineErrors)
@click.version_option(package_name="cbmsynth")
def main():
    """cbmsynth: physics-based vibration databases for helicopter-transmission CBM."""
    # the commands only save figures: the non-interactive backend, whatever the display (read
    # when matplotlib is first imported, which the commands do lazily)
    os.environ.setdefault("MPLBACKEND", "Agg")


@main.command("kinematics")
@config_option
@planets_option
@click.option("--speed", type=FINITE, default=6060.0, show_default=True, help="input speed, rpm")
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@_user_errors
def kinematics_cmd(config, planets, speed, as_json):
    """Shaft speeds, total ratio and mesh frequencies from the tooth counts."""
    from .solve.kinematics import kinematics

    kin = kinematics(_model(config, planets), _rpm("--speed", speed))
    click.echo(json.dumps(kin.to_dict(), indent=2) if as_json else kin.to_text())


@main.command("modes")
@config_option
@planets_option
@click.option("--speed", type=FINITE, default=6060.0, show_default=True, help="input speed, rpm")
@click.option(
    "--max-freq",
    type=_Finite(min=0),
    default=10000.0,
    show_default=True,
    help="list modes up to this frequency, Hz",
)
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    default=None,
    help="draw a mode shape (Fig. 5 style) to this PNG",
)
@click.option(
    "--mode",
    "mode_index",
    type=click.IntRange(min=0),
    default=None,
    help="mode index to draw (default: the mode nearest 3,230 Hz, the paper's Fig. 5)",
)
@click.option(
    "--damped",
    is_flag=True,
    help="include the config's forced-response damping (default: undamped, as the paper)",
)
@_user_errors
def modes_cmd(config, planets, speed, max_freq, as_json, plot, mode_index, damped):
    """Natural frequencies, damping ratios and mode kinds (state space, with gyroscopics)."""
    from .solve.damping import damping_matrix
    from .solve.kinematics import check_speed
    from .solve.modal import modal_analysis

    _rpm("--speed", speed)
    _output_file("--plot", plot)
    model = _model(config, planets)
    damping = damping_matrix(model) if damped else None
    result = modal_analysis(model, check_speed(speed, "--speed"), damped=damped, damping=damping)
    click.echo(json.dumps(result.to_dict(max_freq), indent=2) if as_json
               else result.to_text(max_freq))
    if plot:
        from .report.figures import save_figure

        k = result.nearest(3230.0) if mode_index is None else mode_index
        if k >= len(result):
            raise InputError("--mode", f"the model has {len(result)} modes", mode_index)
        save_figure(result.plot_shape(model, k), plot, dpi=120)
        click.echo(f"mode {k} ({result.frequencies_hz[k]:.1f} Hz) drawn to {plot}", err=True)


@main.command("campbell")
@config_option
@planets_option
@click.option("--speeds", required=True, help="input speed range A:B:N, rpm")
@click.option("--max-freq", type=_Finite(min=0, min_open=True), default=10000.0,
              show_default=True, help="track modes up to this frequency, Hz")
@click.option("--plot", type=click.Path(dir_okay=False), required=True, help="PNG to write")
@click.option("--json", "as_json", is_flag=True, help="print the tracked frequencies as JSON")
@_user_errors
def campbell_cmd(config, planets, speeds, max_freq, plot, as_json):
    """Campbell diagram: natural frequencies against input speed, with mesh-order lines."""
    from .report.figures import save_figure
    from .solve.campbell import campbell

    speed_values = _speed_range(speeds)
    _output_file("--plot", plot)
    result = campbell(_model(config, planets), speed_values, max_freq)
    save_figure(result.plot(), plot, dpi=120)
    if as_json:
        click.echo(json.dumps(result.to_dict(), indent=2))
    click.echo(f"{result.n_modes} modes over {len(result.speeds_rpm)} speeds drawn to {plot}",
               err=True)


@main.command("population")
@config_option
@planets_option
@click.option("--units", "n_units", type=click.IntRange(min=1), default=50, show_default=True,
              help="gearbox units 0..N-1")
@click.option("--speed", type=FINITE, default=6060.0, show_default=True, help="input speed, rpm")
@click.option("--torque", type=FINITE, default=350.1, show_default=True, help="input torque, N m")
@click.option("--noise", type=_Finite(min=0), default=0.02, show_default=True,
              help="sensor noise, rms g")
@click.option("--floor", "floor_g", type=_Finite(min=0), default=1.5, show_default=True,
              help="broadband structural floor, rms g")
@click.option("--json", "as_json", is_flag=True, help="print JSON (per unit and the summary)")
@_user_errors
def population_cmd(config, planets, n_units, speed, torque, noise, floor_g, as_json):
    """The healthy population of a design: how gearbox units differ at one condition (mesh-line
    spread across units, tooth-to-tooth energy, FM4, raw kurtosis, level) at the first channel."""
    from .report.population import population
    from .signals.case import MAX_SPEED_RPM, MAX_TORQUE_NM, MIN_SPEED_RPM, SignalSettings

    if not MIN_SPEED_RPM <= speed <= MAX_SPEED_RPM:
        raise InputError("--speed", f"must be in [{MIN_SPEED_RPM:g}, {MAX_SPEED_RPM:g}] rpm",
                         speed)
    if not 0 <= torque <= MAX_TORQUE_NM:
        raise InputError("--torque", f"must be in [0, {MAX_TORQUE_NM:g}] N m", torque)
    result = population(_model(config, planets), n_units, speed, torque,
                        SignalSettings(noise_g=noise, floor_g=floor_g))
    if as_json:
        click.echo(json.dumps(result, indent=1))
        return
    s = result["summary"]
    spread = ", ".join(f"{v:.2f}" for v in s["mesh_harmonic_spread_db"])
    click.echo(f"{s['n_units']} healthy units at {speed:g} rpm / {torque:g} N m, {s['channel']}")
    click.echo(f"  mesh-harmonic spread across units (dB, h1..): {spread}")
    click.echo(f"  difference signal / TSA energy: median {s['difference_share_median']:.4f}, "
               f"min {s['difference_share_min']:.4f}")
    click.echo(f"  FM4: mean {s['fm4_mean']:.2f}, sd {s['fm4_std']:.2f}")
    click.echo(f"  raw kurtosis: median {s['kurtosis_median']:.2f}, "
               f"{100 * s['kurtosis_share_in_2_5_to_3_5']:.0f} % of units in 2.5-3.5")
    click.echo(f"  noise-free rms: median {s['clean_rms_g_median']:.2f} g")


@main.command("harmonics")
@config_option
@planets_option
@click.option("--channel", default="ring_gear", show_default=True, help="channel name")
@click.option("--speed", type=FINITE, default=6060.0, show_default=True, help="input speed, rpm")
@click.option("--torque", type=FINITE, default=350.1, show_default=True, help="input torque, N m")
@click.option("--max-freq", type=_Finite(min=1), default=10000.0, show_default=True,
              help="highest frequency listed, Hz")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="also write the ring gear's sideband figure (3 and 4 planets) to this PNG")
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@_user_errors
def harmonics_cmd(config, planets, channel, speed, torque, max_freq, plot, as_json):
    """The mesh harmonics one channel shows (spiral bevel and planetary, noise-free, nominal
    design) with their levels: the paper's Fig. 3 count."""
    from .report.planetary import mesh_harmonics, sideband_figure
    from .signals.case import MAX_SPEED_RPM, MIN_SPEED_RPM
    from .signals.sensors import default_channels

    if not MIN_SPEED_RPM <= speed <= MAX_SPEED_RPM:
        raise InputError("--speed", f"must be in [{MIN_SPEED_RPM:g}, {MAX_SPEED_RPM:g}] rpm",
                         speed)
    model = _model(config, planets)
    names = [c.name for c in default_channels(model)]
    if channel not in names:
        raise InputError("--channel", f"unknown channel (known: {', '.join(names)})", channel)
    rows = mesh_harmonics(model, channel, speed, torque, max_freq)
    if plot:
        sideband_figure({n: _model(config, n) for n in (3, 4)}, plot, speed)
    if as_json:
        click.echo(json.dumps(rows, indent=1))
        return
    click.echo(f"{len(rows)} mesh harmonics below {max_freq:g} Hz at {channel}, {speed:g} rpm:")
    for r in rows:
        click.echo(f"  {r['family']:>14} h{r['harmonic']:<3d} {r['frequency_hz']:9.1f} Hz  "
                   f"{r['amplitude_g']:.3g} g")


@main.command("sensitivity")
@config_option
@click.option(
    "--params",
    default=None,
    help="comma-separated parameter names (default: all but the check parameters; see --list)",
)
@click.option("--speed", type=FINITE, default=6060.0, show_default=True, help="input speed, rpm")
@click.option("--torque", type=FINITE, default=350.1, show_default=True, help="input torque, N m")
@planets_option
@click.option(
    "--step", type=FINITE, default=0.01, show_default=True, help="relative step (0 < step < 0.5)"
)
@click.option("--max-freq", type=FINITE, default=10000.0, show_default=True,
              help="natural frequencies studied up to this, Hz")
@click.option("--channel", default=None, help="sensor of the amplitudes (default: the first)")
@click.option("--out", type=click.Path(), default=None, help="directory for the table, JSON, plot")
@click.option("--json", "as_json", is_flag=True, help="print the JSON document")
@click.option("--list", "list_only", is_flag=True, help="list the parameters and exit")
@_user_errors
def sensitivity_cmd(
    config, params, speed, torque, planets, step, max_freq, channel, out, as_json, list_only
):
    """Normalised sensitivities (dy/y)/(dp/p) of the natural frequencies and of a channel's
    mesh-harmonic amplitudes to the model's parameters, by central differences."""
    from . import load_config
    from .analysis.sensitivity import (
        check_step,
        parameter_registry,
        select_parameters,
        sensitivity_study,
    )
    from .solve.kinematics import check_speed

    cfg = load_config(config)
    registry = parameter_registry(cfg)
    if list_only:
        for p in registry.values():
            flag = "" if p.default else "  (not in the default set)"
            click.echo(f"{p.name:<40} {p.source:<8} {p.nominal:12.4g} {p.unit:<8} "
                       f"{p.description}{flag}")
        return
    chosen = select_parameters(registry, params, "--params")
    h = check_step(step, "--step")
    speed = _rpm("--speed", check_speed(speed, "--speed"))
    if not np.isfinite(torque) or torque < 0:
        raise InputError("--torque", "must be a finite torque >= 0 N m", torque)
    if not np.isfinite(max_freq) or max_freq <= 0:
        raise InputError("--max-freq", "must be a positive frequency, Hz", max_freq)
    if out is None:
        raise InputError("--out", "a directory for the results is required")
    _output_folder("--out", out)
    from .report.sensitivity import summary_lines, write_study

    def progress(i, n, name):
        click.echo(f"[{i + 1}/{n}] {name}", err=True)

    result = sensitivity_study(
        cfg, chosen, h, speed, torque, planets, channel, max_freq, progress=progress
    )
    paths = write_study(result, out)
    if as_json:
        click.echo(json.dumps(result.to_dict(), indent=2))
    else:
        for line in summary_lines(result):
            click.echo(line)
    click.echo(f"wrote {', '.join(str(p) for p in paths.values())}", err=True)


def _fluctuation(text: str) -> tuple[float, float | None]:
    """``PCT[@HZ]`` -> (pct, hz or None)."""
    pct, _, hz = str(text).partition("@")
    try:
        return float(pct), (float(hz) if hz else None)
    except ValueError:
        raise InputError("--speed-fluctuation", "expected PCT or PCT@HZ, e.g. 0.5@2",
                         text) from None


def _ramp(text: str) -> tuple[float, float]:
    """``ramp:A:B`` -> (A, B) rpm."""
    parts = str(text).split(":")
    try:
        if len(parts) != 3 or parts[0] != "ramp":
            raise ValueError
        start, end = float(parts[1]), float(parts[2])
    except ValueError:
        raise InputError("--profile", "expected ramp:A:B (rpm from, rpm to)", text) from None
    from .signals.case import MAX_SPEED_RPM, MIN_SPEED_RPM

    if not (MIN_SPEED_RPM <= start <= MAX_SPEED_RPM and MIN_SPEED_RPM <= end <= MAX_SPEED_RPM):
        raise InputError(
            "--profile", f"both ends of the ramp must be in [{MIN_SPEED_RPM:g}, "
            f"{MAX_SPEED_RPM:g}] rpm", text
        )
    return start, end


def _tachometers(specs, jitter: float) -> list[dict]:
    """``--tacho SHAFT[:PPR]`` options -> tachometer settings (default: one 1/rev on A)."""
    if not specs:
        specs = ("A:1",)
    if any(s.lower() == "none" for s in specs):
        if len(specs) > 1:
            raise InputError("--tacho", "'none' cannot be combined with tachometers", specs)
        return []
    out = []
    for text in specs:
        shaft, _, ppr = text.partition(":")
        try:
            pulses = int(ppr) if ppr else 1
        except ValueError:
            raise InputError("--tacho", "expected SHAFT or SHAFT:PPR, e.g. A:1", text) from None
        out.append({"name": f"tacho_{shaft}" if pulses == 1 else f"tacho_{shaft}_{pulses}",
                    "shaft": shaft, "pulses_per_rev": pulses, "jitter_s": jitter})
    return out


@main.command("simulate")
@config_option
@click.option(
    "--wear",
    type=FINITE,
    default=0.0,
    show_default=True,
    help="wear severity (0 normal, 1 the paper's worn pattern)",
)
@click.option("--speed", type=FINITE, default=None, help="input speed, rpm  [default: 6060]")
@click.option("--torque", type=FINITE, default=350.1, show_default=True, help="input torque, N m")
@click.option("--planets", type=int, default=None, help="number of planets (default: the config's)")
@click.option(
    "--speed-fluctuation",
    default=None,
    metavar="PCT[@HZ]",
    help="speed fluctuation: peak % of a sine at HZ (default 2 Hz), or with --random rms % "
    "in a band up to HZ",
)
@click.option("--random", "random_fluctuation", is_flag=True,
              help="band-limited random speed fluctuation instead of a sine")
@click.option(
    "--torque-fluctuation",
    type=FINITE,
    default=0.0,
    show_default=True,
    metavar="PCT",
    help="torque ripple at the main rotor's blade-passage order, peak %",
)
@click.option("--profile", "ramp", default=None, metavar="ramp:A:B",
              help="linear speed ramp from A to B rpm over the record")
@click.option(
    "--tacho",
    multiple=True,
    metavar="SHAFT[:PPR]",
    help="tachometer on SHAFT with PPR pulses per rev (repeatable; 'none' for no tachometer) "
    "[default: A:1]",
)
@click.option("--tacho-jitter", type=FINITE, default=0.0, show_default=True,
              help="tachometer trigger timing jitter, rms, s")
@click.option("--duration", type=FINITE, default=1.0, show_default=True, help="record length, s")
@click.option("--fs", type=FINITE, default=25600.0, show_default=True, help="sampling rate, Hz")
@click.option("--noise", type=FINITE, default=0.0, show_default=True, help="noise rms, g")
@click.option("--floor", "floor_g", type=FINITE, default=0.0, show_default=True, metavar="G",
              help="broadband structural floor, rms g")
@click.option("--floor-shape", default="white", show_default=True, metavar="SHAPE",
              help="the floor's PSD: white, pink, or a slope in dB/octave")
@click.option("--floor-modulation", type=FINITE, default=0.0, show_default=True, metavar="M",
              help="the floor amplitude-modulated at the mesh period by 1 + M cos, M in [0, 1]")
@click.option("--sources", is_flag=True,
              help="add the config's engine and rotor order lines ([background])")
@click.option("--seed", type=int, default=0, show_default=True, help="noise seed")
@click.option("--unit", "unit_id", type=int, default=None, metavar="N",
              help="gearbox unit N >= 0: its tooth errors, runout, bearings, damping and sensor "
              "mounts (default: the nominal design)")
@click.option("--fault", "faults", multiple=True, metavar="TYPE:PART[:KEY=VALUE...]",
              help="a local fault, e.g. crack:pinion:tooth=3:depth=1.5mm, spall:gear:tooth=5:"
              "length=2mm:width=3mm, chip:pinion:fraction=0.5, bearing_outer:A_duplex_ball:"
              "length=1mm (repeat, or join with +, for several)")
@click.option("--channels", default=None, help="comma-separated channel names (default: all)")
@click.option("--units", type=click.Choice(["m/s^2", "g"]), default="m/s^2", show_default=True,
              help="acceleration units of the file")
@click.option("--out", required=True, type=click.Path(), help="FILE.zarr or FILE.nc")
@click.option("--overwrite", is_flag=True, help="replace an existing output")
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    default=None,
    help="PNG: the first channel (0.05 s, spectrum in dB, spectrogram) and the tachometer",
)
@_user_errors
def simulate_cmd(
    config,
    wear,
    speed,
    torque,
    planets,
    speed_fluctuation,
    random_fluctuation,
    torque_fluctuation,
    ramp,
    tacho,
    tacho_jitter,
    duration,
    fs,
    noise,
    floor_g,
    floor_shape,
    floor_modulation,
    sources,
    seed,
    unit_id,
    faults,
    channels,
    units,
    out,
    overwrite,
    plot,
):
    """Simulate one case: accelerometer signals from the mesh-load forcing."""
    from . import build_model, load_config
    from .signals.case import Case
    from .signals.io import write_signals
    from .signals.simulate import simulate

    _output_file("--out", out)
    _output_file("--plot", plot)
    cfg = load_config(config)
    if planets is None:
        planets = cfg.planetary[0].n_planets if cfg.planetary else 1
    names = tuple(c.strip() for c in channels.split(",")) if channels else None
    if channels is not None and not channels.strip():
        raise InputError("--channels", "empty (leave it out for every channel)", channels)
    if any(not f.strip() for f in faults):
        raise InputError("--fault", "empty (leave it out, or give 'none', for no local fault)",
                         next(f for f in faults if not f.strip()))
    profile = {"torque_fluctuation_pct": torque_fluctuation}
    if speed_fluctuation is not None:
        pct, hz = _fluctuation(speed_fluctuation)
        profile["speed_fluctuation"] = "random" if random_fluctuation else "sine"
        profile["speed_fluctuation_pct"] = pct
        if hz is not None:
            profile["speed_fluctuation_hz"] = hz
    elif random_fluctuation:
        raise InputError("--random", "needs --speed-fluctuation PCT[@HZ]")
    if ramp is not None:
        start, profile["ramp_to_rpm"] = _ramp(ramp)
        if speed is not None and speed != start:
            raise InputError("--speed", f"conflicts with --profile {ramp} (the ramp starts at "
                             f"{start:g} rpm)", speed)
        speed = start
    case = Case.from_dict(
        {
            "input_speed_rpm": 6060.0 if speed is None else speed,
            "input_torque_nm": torque,
            "n_planets": planets,
            "wear_severity": wear,
            "unit": unit_id,
            "faults": list(faults),
            "seed": seed,
            "profile": profile,
            "signal": {
                "fs_hz": fs,
                "duration_s": duration,
                "noise_g": noise,
                "floor_g": floor_g,
                "floor_shape": floor_shape,
                "floor_modulation": floor_modulation,
                "sources": sources,
                "channels": names,
                "units": units,
                "tachometers": _tachometers(tacho, tacho_jitter),
            },
        }
    )
    model = build_model(cfg, n_planets=planets if cfg.planetary else None)
    ds = simulate(model, case)
    try:
        path = write_signals(ds, out, overwrite=overwrite)
    except OSError as err:  # a read-only mount, a full disk: what the checks above cannot see
        raise InputError("--out", f"cannot write: {err.strerror or err.__class__.__name__}",
                         _shown(out)) from None
    click.echo(
        f"{ds.sizes['channel']} channels x {ds.sizes['time']} samples "
        f"({len(ds.attrs['harmonics_hz'])} excitation lines) written to {path}"
    )
    if ds.attrs["dropped_harmonics_hz"]:
        click.echo(
            f"note: lines at or above fs/2 dropped: {ds.attrs['dropped_harmonics_hz']}", err=True
        )
    if plot:
        from .report.figures import save_figure
        from .report.signals import plot_record

        save_figure(plot_record(ds), plot, dpi=110)


@main.command("indicators")
@click.argument("file", type=click.Path())
@click.option(
    "--reference",
    type=click.Path(),
    default=None,
    help="healthy signal file at the same operating condition (enables FE2)",
)
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@_user_errors
def indicators_cmd(file, reference, as_json):
    """Condition indicators of a signal file written by `cbmsynth simulate`.

    FILE is the .zarr or .nc file.
    """
    from . import build_model, load_config
    from .signals.io import read_signals
    from .signals.monitoring import dataset_indicators

    _signal_file("signal file", file)
    _signal_file("--reference", reference)
    ds = read_signals(file)
    ref = read_signals(reference) if reference else None
    cfg = load_config(ds.attrs["config"])
    model = build_model(cfg, n_planets=int(ds.attrs["n_planets"]) if cfg.planetary else None)
    result = dataset_indicators(model, ds, ref)
    if as_json:
        click.echo(json.dumps(result, indent=2))
        return
    channels = list(result["channels"])
    names = list(result["channels"][channels[0]])
    click.echo(f"{'indicator':<22}" + "".join(f"{c:>20}" for c in channels))
    for name in names:
        row = [result["channels"][c][name] for c in channels]
        click.echo(
            f"{name:<22}"
            + "".join("                 n/a" if v is None else f"{v:20.5g}" for v in row)
        )


@main.command("sweep", epilog=f"Built-in sweeps: {', '.join(builtin_sweeps())}.")
@click.argument("spec", type=click.Path())
@click.option(
    "--catalog", default=None, help="catalog folder or fsspec URL (default: catalog/<name>)"
)
@click.option(
    "--workers",
    type=workers_type,
    default=None,
    help=f"worker processes of the embedded local cluster (default: one per core; at most "
    f"{MAX_WORKERS}, 4 per core)",
)
@click.option(
    "--scheduler", default=None, help="an existing Dask cluster: tcp:// address or scheduler file"
)
@click.option(
    "--batch-size",
    type=click.IntRange(min=1),
    default=16,
    show_default=True,
    help="cases per task and per Zarr chunk",
)
@click.option("--overwrite", is_flag=True, help="replace a catalog of a different sweep")
@click.option("--quiet", is_flag=True, help="no progress bar nor dashboard link")
@click.option("--dry-run", is_flag=True,
              help="load and check the spec and its config, say what would run, and stop")
@_user_errors
def sweep_cmd(spec, catalog, workers, scheduler, batch_size, overwrite, quiet, dry_run):
    """Run (or resume) a sweep into a Parquet + Zarr catalog.

    SPEC is a built-in sweep name (listed below) or a sweep spec TOML file.
    """
    from .sweep.engine import describe_sweep, run_sweep

    _catalog_location("--catalog", catalog, output=True)
    if dry_run:
        click.echo(describe_sweep(spec, catalog=catalog, batch_size=batch_size))
        return
    _scheduler_address(scheduler)
    try:
        report = run_sweep(
            spec,
            catalog=catalog,
            workers=workers,
            scheduler=scheduler,
            overwrite=overwrite,
            batch_size=batch_size,
            progress=not quiet,
        )
    except KeyboardInterrupt:
        click.echo(
            "\ninterrupted: committed batches are kept; run the same command to resume", err=True
        )
        sys.exit(130)
    _print_report(report)
    if report.n_failed or report.batch_errors:
        sys.exit(1)


def _print_report(report) -> None:
    done = report.n_ok + report.n_failed
    click.echo(
        f"{report.catalog}: {report.n_cases} cases in {report.n_batches} batches; ran "
        f"{report.batches_run} batches ({done} cases, {report.n_ok} ok, "
        f"{report.n_failed} failed) in {report.seconds:.1f} s"
        + (f", {report.cases_per_s:.1f} cases/s" if done else " (already complete)")
    )
    for case_id, reason in report.failures[:10]:
        click.echo(f"failed: {case_id}: {reason}", err=True)
    if report.n_failed > 10:
        click.echo(
            f"... and {report.n_failed - 10} more failed cases (cbmsynth query "
            f"{report.catalog} --where \"status == 'failed'\" --columns case_id,error)",
            err=True,
        )
    for batch, reason in report.batch_errors:
        click.echo(f"batch {batch} not written: {reason} (rerun to retry)", err=True)
    for note in report.notes:
        click.echo(f"note: {note}", err=True)


#: manifest keys the commands read, and their JSON types
_MANIFEST_KEYS = {
    "name": str,
    "status": str,
    "config_name": str,
    "channels": list,
    "tachometers": list,
    "fs_hz": (int, float),
    "n_samples": int,
    "n_cases": int,
    "n_batches": int,
}


def _open_catalog(path):
    from .catalog.reader import Catalog

    _catalog_location("catalog", path)
    cat = Catalog.open(path)
    manifest = cat.manifest
    for key, kind in _MANIFEST_KEYS.items():
        value = manifest.get(key)
        if value is None:
            raise InputError("catalog", f"manifest.json has no {key!r} (cbmsynth verify "
                             "checks a catalog)", _shown(path))
        if not isinstance(value, kind) or isinstance(value, bool):
            raise InputError("catalog", f"manifest.json: {key!r} is {type(value).__name__}, "
                             f"not {getattr(kind, '__name__', 'number')}", _shown(path))
        if kind is list and not all(isinstance(v, str) for v in value):
            raise InputError("catalog", f"manifest.json: {key!r} is not a list of names",
                             _shown(path))
    return cat


@main.command("query")
@click.argument("catalog")
@click.option(
    "--where", "where", default=None, help='filter, e.g. "wear_severity > 0.4 and n_planets == 4"'
)
@click.option(
    "--columns", default=None, help="comma-separated columns (default: parameters, labels and ids)"
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["table", "csv", "json", "parquet"]),
    default="table",
    show_default=True,
    help="output format (parquet writes --out)",
)
@click.option(
    "--out",
    type=click.Path(dir_okay=False),
    default=None,
    help="file for --format parquet (required there)",
)
@_user_errors
def query_cmd(catalog, where, columns, fmt, out):
    """Select cases of a catalog.

    CATALOG is a catalog folder or fsspec URL.
    """
    where = _where_text(where)
    if columns is not None and not columns.strip():
        raise InputError("--columns", "empty (leave it out for the default columns)", columns)
    if fmt == "parquet":
        _output_file("--out", out)
    cat = _open_catalog(catalog)
    default = [
        "case_id",
        "input_speed_rpm",
        "input_torque_nm",
        "speed_fluctuation_pct",
        "torque_fluctuation_pct",
        "n_planets",
        "wear_severity",
        "replicate",
        "severity_class",
        "status",
    ]
    cols = [c.strip() for c in columns.split(",")] if columns else None
    frame = cat.cases(where, columns=cols, include_failed=True)  # failed rows too: see status
    if cols is None:
        frame = frame[[c for c in default if c in frame]]
    if fmt == "parquet":
        if not out:
            raise InputError("--out", "is required with --format parquet")
        frame.to_parquet(out, index=False)
        click.echo(f"{len(frame)} cases written to {out}", err=True)
    elif fmt == "csv":
        click.echo(frame.to_csv(index=False), nl=False)
    elif fmt == "json":
        click.echo(frame.to_json(orient="records", indent=1))
    else:
        click.echo(frame.to_string(index=False) if len(frame) else "(no cases)")
        click.echo(f"{len(frame)} cases", err=True)


@main.command("signature")
@click.argument("catalog")
@click.option("--speed", type=FINITE, required=True, help="input speed, rpm")
@click.option("--torque", type=FINITE, required=True, help="input torque, N m")
@click.option("--planets", type=click.IntRange(min=1), required=True, help="number of planets")
@click.option("--wear", type=_Finite(min=0), default=0.0, show_default=True,
              help="wear severity of the reference")
@click.option("--json", "as_json", is_flag=True, help="print the line signature as JSON")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="PNG of the spectra")
@_user_errors
def signature_cmd(catalog, speed, torque, planets, wear, as_json, plot):
    """The reference amplitude spectrum at the nearest operating point of a catalog.

    CATALOG is a catalog folder or fsspec URL.
    """
    _output_file("--plot", plot)
    from .report.catalog import plot_signature, signature_text, signature_to_dict

    cat = _open_catalog(catalog)
    sig = cat.signature(speed, torque, planets, wear)
    click.echo(json.dumps(signature_to_dict(sig), indent=2) if as_json else signature_text(sig))
    if plot:
        from .report.figures import save_figure

        save_figure(plot_signature(sig), plot, dpi=110)


@main.command("info")
@click.argument("catalog")
@click.option("--json", "as_json", is_flag=True, help="print JSON")
@_user_errors
def info_cmd(catalog, as_json):
    """Counts per label, parameter ranges and size on disk of a catalog.

    CATALOG is a catalog folder or fsspec URL.
    """
    info = _open_catalog(catalog).info()
    if as_json:
        click.echo(json.dumps(info, indent=2))
        return
    click.echo(
        f"{info['catalog']} ({info['name']}, config {info['config']}): {info['status']}, "
        f"batches {info['batches']}, {info['n_ok']} ok / {info['n_failed']} failed of "
        f"{info['n_cases_planned']} planned, {info['size_bytes'] / 2**20:.1f} MiB"
    )
    for label, counts in info["counts"].items():
        click.echo(f"  {label:<15} " + ", ".join(f"{k}: {v}" for k, v in counts.items()))
    for name, r in info["ranges"].items():
        if r:
            click.echo(f"  {name:<15} {r[0]:g} .. {r[1]:g}")
    click.echo(f"  channels        {', '.join(info['channels'])}")


@main.command("evaluate")
@click.argument("catalog")
@click.option("--far", type=FINITE, default=1e-3, show_default=True,
              help="false-alarm rate of the thresholds, in (0, 1)")
@click.option("--group", default="unit_id", show_default=True,
              help="column of independent units (held-out check: each value's healthy cases "
              "against thresholds set without it, up to five folds); 'none' for no check")
@click.option("--indicator", "indicators", multiple=True, metavar="NAME[__CHANNEL]",
              help="indicators to evaluate (default: all); repeat for several")
@click.option("--where", default=None, help='filter the cases first, e.g. "n_planets == 4"')
@click.option("--by", default=None, metavar="COLUMN",
              help="also score thresholds set at each value of COLUMN at every other value")
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="directory for tables (Parquet, CSV), JSON, figures and report.md")
@click.option("--json", "as_json", is_flag=True, help="print the evaluation as JSON")
@_user_errors
def evaluate_cmd(catalog, far, group, indicators, where, by, out, as_json):
    """Thresholds at a false-alarm rate, detection by fault type and severity, ROC, AUC and POD
    of every indicator of a catalog.

    CATALOG is a catalog folder or fsspec URL.
    """
    from .analysis.evaluation import evaluate, indicator_columns, transfer
    from .report.evaluation import report_text, to_json, write_report

    where = _where_text(where)
    _output_folder("--out", out)
    frame = _open_catalog(catalog).cases(where)
    if frame.empty:
        raise InputError("catalog", "no committed case matches", where or catalog)
    columns = None
    if indicators:
        available = indicator_columns(frame)
        columns = []
        for name in indicators:
            match = [c for c in available if c == name or c.split("__")[0] == name]
            if not match:
                names = sorted({c.split("__")[0] for c in available})
                raise InputError("--indicator", f"not an indicator ({', '.join(names)})", name)
            columns += [c for c in match if c not in columns]
    ev = evaluate(frame, far=far, group=None if group == "none" else group, columns=columns)
    if by is not None:
        ev.settings["transfer_by"] = by
        table = transfer(frame, by, far=far, columns=columns)
        if out:
            Path(out).mkdir(parents=True, exist_ok=True)
            table.to_csv(Path(out) / "transfer.csv", index=False)
    if out:
        files = write_report(ev, out)
        click.echo(f"wrote {len(files)} files to {out}/ (report.md, roc.png, pod.png, "
                   "heatmap.png, tables)", err=as_json)
    if as_json:
        click.echo(to_json(ev))
    else:
        click.echo(report_text(ev), nl=False)


@main.command("reproduce")
@click.option(
    "--out",
    required=True,
    type=click.Path(file_okay=False),
    help="directory for the figures, summary.json and README.md",
)
@click.option(
    "--planets", type=click.IntRange(min=1), default=4, show_default=True, help="number of planets"
)
@click.option(
    "--seeds",
    type=click.IntRange(min=10),
    default=1000,
    show_default=True,
    help="noise seeds (healthy records) for the FE2 false-alarm threshold",
)
@click.option(
    "--noise", type=FINITE, default=0.02, show_default=True, help="measurement noise rms, g (> 0)"
)
@click.option("--overwrite", is_flag=True, help="write into a non-empty existing directory")
@_user_errors
def reproduce_cmd(out, planets, seeds, noise, overwrite):
    """Reproduce the paper's diagnostics (Figs. 5, 7-11) with a README comparing them."""
    from pathlib import Path

    from .paper import reproduce

    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError("--out", "is a file, not a directory", out)
    _output_folder("--out", out)
    if path.is_dir() and any(path.iterdir()) and not overwrite:
        raise InputError(
            "--out", "exists and is not empty (give --overwrite to write into it)", out
        )
    s = reproduce(path, n_planets=planets, noise_g=noise, n_seeds=seeds)
    click.echo(
        f"{s['n_dof']} dof, ratio {s['ratio']:.4f}; kurtosis normal "
        f"{s['kurtosis_normal']:.3f}, worn {s['kurtosis_worn']:.3f} (threshold 7); "
        f"FE2 worn {s['fe2_max']:.4g} vs threshold {s['fe2_threshold']:.3g}; "
        f"{s['run_s']:.1f} s"
    )
    click.echo(f"figures, summary.json and README.md in {path}/")


@main.command("verify")
@click.argument("catalog")
@click.option(
    "--repair",
    is_flag=True,
    help="remove uncommitted or partial batches and committed "
    "batches that fail their checksums (a resumed sweep regenerates them), then verify "
    "again",
)
@click.option("--json", "as_json", is_flag=True, help="print the report as JSON")
@_user_errors
def verify_cmd(catalog, repair, as_json):
    """Check a catalog's manifest, arrays, fragments and commit markers; exit 1 on problems.

    CATALOG is a catalog folder or fsspec URL.
    """
    from .catalog.verify import verify

    _catalog_location("catalog", catalog)
    report = verify(catalog, repair=repair)
    if as_json:
        click.echo(json.dumps(report.to_dict(), indent=2))
    else:
        if repair:
            for line in report.found:
                click.echo(f"found: {line}")
            for line in report.repaired:
                click.echo(f"repair: {line}")
        for line in report.problems:
            click.echo(line)
        batches = (
            f"{report.n_committed}/{report.n_batches} batches committed"
            if report.n_batches is not None
            else "manifest unusable"
        )
        if report.ok:
            fixed = f", {len(report.repaired)} repairs" if report.repaired else ""
            click.echo(f"{catalog}: ok ({batches}{fixed})")
        else:
            hint = (
                f", {report.n_repairable} repairable with --repair"
                if report.n_repairable and not repair
                else ""
            )
            click.echo(f"{catalog}: {len(report.problems)} problem(s) ({batches}{hint})")
    if not report.ok:
        sys.exit(1)


@main.command("run")
@click.option("--spec", default="default", show_default=True, help=SPEC_HELP)
@click.option("--catalog", default="catalog/default", show_default=True,
              help="catalog folder or fsspec URL")
@click.option("--reports", default="reports", show_default=True, help="folder for figures")
@click.option("--workers", type=workers_type, default=None,
              help=f"worker processes (default: one per core; at most {MAX_WORKERS})")
@_user_errors
def run_cmd(spec, catalog, reports, workers):
    """The main job: the default sweep into catalog/default, its summary and a few figures."""
    from pathlib import Path

    from .report.catalog import plot_catalog_overview, plot_signature
    from .sweep.engine import run_sweep

    _catalog_location("--catalog", catalog, output=True)
    _output_folder("--reports", reports)
    report = run_sweep(spec, catalog=catalog, workers=workers)
    _print_report(report)
    cat = _open_catalog(catalog)
    info = cat.info()
    click.echo(
        f"catalog: {info['n_ok']} cases, {info['size_bytes'] / 2**20:.1f} MiB; "
        + "; ".join(f"{k}: {v}" for k, v in info["counts"]["severity_class"].items())
    )
    out = Path(reports)
    out.mkdir(parents=True, exist_ok=True)
    plot_catalog_overview(cat, out / "indicators_by_fault.png")
    frame = cat.cases()
    row = frame.iloc[0]
    plot_signature(
        cat.signature(row["input_speed_rpm"], row["input_torque_nm"], int(row["n_planets"])),
        out / "reference_signature.png",
    )
    click.echo(f"figures in {out}/: indicators_by_fault.png, reference_signature.png")
    if report.n_failed or report.batch_errors:
        sys.exit(1)


if __name__ == "__main__":
    main()
