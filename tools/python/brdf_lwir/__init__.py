"""brdf_lwir: spectral BRDF correction for airborne LWIR hyperspectral sensing, in Python.

The same C++ libraries as the ``brdf`` command (pybind11): evaluate any catalogue model on
numpy arrays of geometry, fit models to measured data, bake and load correction tables, run
the correction kernel on a cube block, and replay or validate whole flight lines. Campaigns of
many flight lines run on Dask: see ``brdf_lwir.campaign``.

Conventions are the command line's: angles in degrees, wavelengths in um, BRDF in 1/sr,
radiance in W m^-2 sr^-1 um^-1, temperatures in K; local surface frame with z the
macro-surface normal, w_i towards the source, w_s towards the observer, phi_i = 0 and in-plane
forward scatter (specular) at phi_s = 180 deg. Bad input raises ``InputError`` (a ValueError)
with the command line's message; a bad table file raises ``FormatError`` (a ValueError).

    import numpy as np, brdf_lwir as brdf
    al = brdf.Model.load("examples/materials/polished_aluminium.toml")
    theta_s = np.linspace(0.0, 80.0, 161)
    f = al.eval(10.0, 35.0, 0.0, theta_s, 180.0)      # 1/sr across the specular lobe
    print(theta_s[f.argmax()], f.max(), al.dhr(10.0, 35.0))
"""
import os as _os

import numpy as _np

from ._brdf import (  # noqa: F401
    FitResult,
    FormatError,
    InputError,
    Model,
    Table,
    bake,
    catalogue,
    model_names,
    nav_geometry,
    read_cube,
    read_nav,
)
from . import _brdf

__all__ = [
    "FitResult", "FormatError", "InputError", "Model", "Table", "bake", "catalogue",
    "correct", "fit", "load_table", "model_names", "nav_geometry", "read_cube", "read_nav",
    "replay", "validate",
]

_MEASUREMENT_COLUMNS = ("wavelength_um", "theta_i_deg", "phi_i_deg", "theta_s_deg",
                        "phi_s_deg", "brdf_per_sr", "sigma_per_sr")


def _columns(data):
    """Measurement columns of a mapping, a numpy structured array or a pandas DataFrame."""
    names = getattr(getattr(data, "dtype", None), "names", None)
    if names is None:
        names = list(data.keys()) if hasattr(data, "keys") else []
    return {name: _np.asarray(data[name], dtype=float)
            for name in _MEASUREMENT_COLUMNS if name in names}


def fit(data, model, *, metric="log", loss="none", loss_scale=1.0, use_sigma=True, seed=1,
        starts=8, max_iterations=200, fix="", free="", start="", bounds="", law="",
        drop_bad=False, min_brdf_per_sr=None, exclude_specular_deg=0.0):
    """Fits a catalogue model to measured BRDF samples, all wavelengths jointly (eq 137).

    What ``brdf fit --data D --model M`` does, with the same option names and defaults:
    ``data`` is a measurement CSV path, or columns wavelength_um, theta_i_deg, phi_i_deg,
    theta_s_deg, phi_s_deg, brdf_per_sr[, sigma_per_sr] (a dict of arrays, a structured array
    or a DataFrame; rows are checked by the CSV reader: "<arrays>:L" is row L - 2).
    ``model`` is a catalogue name or a fit-spec TOML path. ``fix``, ``free``, ``start``,
    ``bounds`` and ``law`` take the command line's list syntax ("m=0.1,rho_d", "m=0.01:1",
    "m=power"). Bad rows raise InputError unless ``drop_bad``. ``exclude_specular_deg`` drops
    the samples within that angle of specular (the coherent spike; ``--exclude-specular-deg``).
    Returns a FitResult: .toml, .write(path), .report, .model, .coefficients, .total, ...
    """
    if isinstance(data, (str, _os.PathLike)):
        path, columns = _os.fspath(data), None
    else:
        path, columns = "", _columns(data)
    return _brdf._fit(path, columns, _os.fspath(model), metric, loss, float(loss_scale),
                      bool(use_sigma), int(seed), int(starts), int(max_iterations), fix, free,
                      start, bounds, law, bool(drop_bad),
                      None if min_brdf_per_sr is None else float(min_brdf_per_sr),
                      float(exclude_specular_deg))


def load_table(path):
    """A correction table file (.lut), validated completely (FormatError otherwise)."""
    return Table.load(_os.fspath(path))


# Axis orders of a radiance block, by interleave name: the dimensions are always bands,
# pixels (samples across track) and lines; the kernel's own order is "bip".
_LAYOUTS = {"bip": ("line", "pixel", "band"),
            "bil": ("line", "band", "pixel"),
            "bsq": ("band", "line", "pixel")}
_DIM_ALIASES = {"band": "band", "bands": "band", "wavelength": "band",
                "pixel": "pixel", "pixels": "pixel", "sample": "pixel", "samples": "pixel",
                "x": "pixel", "column": "pixel",
                "line": "line", "lines": "line", "y": "line", "row": "line"}


def correct(table, radiance, *, wi, ws, material=0, interleave="bip"):
    """Runs the correction kernel on a block of a cube, bit for bit as ``brdf replay`` does.

    radiance: at-sensor band radiance (W m^-2 sr^-1 um^-1), a numpy array whose axes are
      lines, pixels and bands in the order ``interleave`` names ("bip": (lines, pixels,
      bands), the kernel's and Spectral Python's order; "bil": (lines, bands, pixels); "bsq":
      (bands, lines, pixels)), or an xarray.DataArray whose dims are named (band, pixel or
      sample, line); converted to float32 as the replay reads it.
    wi, ws: unit vectors towards the sun and the sensor in the local surface frame,
      (lines, pixels, 3) (see nav_geometry()).
    material: a material name or index of the table, or a (lines, pixels) index array.
    Returns a dict of the products emission (W m^-2 sr^-1 um^-1), temperature_K, glint (1),
    lambertian_delta_K, in the radiance's layout (float32), and the kernel's pixel flags
    (lines, pixels) uint32 (lut/runtime/kernel.h bits; the replay's flags product adds the
    firmware's bits 9-12 for saturated counts, bad elements and navigation quality).
    An xarray input gives an xarray.Dataset with the input's dims and coordinates.
    """
    xr_input = hasattr(radiance, "dims") and hasattr(radiance, "transpose")
    if xr_input:
        dims = tuple(radiance.dims)
        try:
            canonical = tuple(_DIM_ALIASES[d] for d in dims)
        except KeyError as e:
            raise InputError(f"radiance dims {dims}: cannot tell which is band, pixel and line "
                             f"(unknown dim {e.args[0]!r})") from None
        order = tuple(dims[canonical.index(k)] for k in _LAYOUTS["bip"])
        values = _np.asarray(radiance.transpose(*order).values)
    else:
        if interleave not in _LAYOUTS:
            raise InputError(f"interleave must be bip, bil or bsq, not {interleave!r}")
        canonical = _LAYOUTS[interleave]
        values = _np.asarray(radiance)
        if values.ndim != 3:
            raise InputError(f"radiance must have 3 dimensions ({', '.join(canonical)}s), "
                             f"it has {values.ndim}")
        values = _np.transpose(values, [canonical.index(k) for k in _LAYOUTS["bip"]])
    block = _np.ascontiguousarray(values, dtype=_np.float32)
    lines, pixels = block.shape[0], block.shape[1]
    if isinstance(material, str) or _np.ndim(material) == 0:
        index = table.material_index(material if isinstance(material, str) else int(material))
        materials = _np.full((lines, pixels), index, dtype=_np.uint32)
    else:
        materials = _np.ascontiguousarray(material, dtype=_np.uint32)
    out = table._correct_bip(block, _np.ascontiguousarray(wi, dtype=float),
                             _np.ascontiguousarray(ws, dtype=float), materials)
    back = [_LAYOUTS["bip"].index(k) for k in canonical]
    spectral = ("emission", "temperature_K", "glint", "lambertian_delta_K")
    result = {k: (_np.transpose(out[k], back) if k in spectral else out[k]) for k in out}
    if not xr_input:
        return result
    import xarray as xr
    pixel_dims = tuple(d for d in dims if _DIM_ALIASES[d] != "band")
    pixel_order = tuple(dims[canonical.index(k)] for k in ("line", "pixel"))
    data_vars = {k: (dims, result[k]) for k in spectral}
    flags = xr.DataArray(result["flags"], dims=pixel_order).transpose(*pixel_dims)
    data_vars["flags"] = flags
    return xr.Dataset(data_vars, coords=radiance.coords)


Table.correct = correct


_REPLAY_KEYS = ("nav", "geometry", "normals", "materials", "material", "calibration",
                "fov_deg", "boresight_roll_deg", "boresight_pitch_deg", "boresight_yaw_deg",
                "flip_across_track", "slope_deg", "aspect_deg", "delta_t_s")


def _inputs(cube, lut, keys):
    inputs = {"cube": _os.fspath(cube), "lut": _os.fspath(lut)}
    for k, v in keys.items():
        if k not in _REPLAY_KEYS:
            raise TypeError(f"unknown replay input {k!r} (known: {', '.join(_REPLAY_KEYS)})")
        if v is not None:
            inputs[k] = _os.fspath(v) if isinstance(v, _os.PathLike) else v
    return inputs


def replay(cube, lut, *, out_dir=".", prefix="replay", interleave="bil", geotiff=False,
           block_lines=64, threads=1, max_lines=0, pictures=True, progress=False, **inputs):
    """Replays a recorded flight line through the correction kernel: ``brdf replay``.

    cube: the radiance or counts cube (ENVI data file or .hdr); lut: the correction table.
    inputs: nav= (navigation file) or geometry= (the firmware's 6-band geometry product), and
    optionally normals=, materials=, material=, calibration=, fov_deg=, boresight_roll_deg=,
    boresight_pitch_deg=, boresight_yaw_deg=, flip_across_track=, slope_deg=, aspect_deg=,
    delta_t_s= (host/replay.h). Writes OUT_DIR/PREFIX_<product>.<interleave> and pictures;
    returns the run's statistics (counts, timings, throughput, products written).
    threads: kernel threads inside this process (0: one per core).
    """
    return _brdf._replay(_inputs(cube, lut, inputs), _os.fspath(out_dir), prefix, interleave,
                         bool(geotiff), int(block_lines), int(threads), int(max_lines),
                         bool(pictures), bool(progress))


def validate(cube, lut, *, scene=None, out_dir=".", prefix="validate", interleave="bil",
             block_lines=64, threads=1, max_lines=0, pictures=True, progress=False,
             rho_tolerance=1e-8, worst_pixels=10, error_map=True, **inputs):
    """Replay with the double-precision reference beside the kernel: ``brdf validate``.

    Same inputs as replay(); scene: the scene file the table was baked from (default: the
    table's PROV scene_file). Returns {"replay": replay statistics, "validation": per-band and
    overall kernel - reference errors (K, relative radiance), worst pixels, pass/fail}.
    """
    return _brdf._validate(_inputs(cube, lut, inputs), _os.fspath(out_dir), prefix, interleave,
                           int(block_lines), int(threads), int(max_lines), bool(pictures),
                           bool(progress), "" if scene is None else _os.fspath(scene),
                           float(rho_tolerance), int(worst_pixels), bool(error_map))
