"""A sweep folder: ``sweep.json``, one ``points/<key>-<id>.npz`` per finished point, ``log.jsonl``,
``.lock`` (held by the one process running the sweep); :class:`SweepResult`.

Point files carry the spec's key in their name, so points of different specs never collide, and the
sha256 of their content under that key: an edited (or truncated) point file is reported with a
warning and computed again."""
from __future__ import annotations

import hashlib
import json
import time
import warnings
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import FileFormatError, ParameterError
from ..support import dumps, exclusive_lock, make_folder, optional_import, read_npz, write_npz, write_text
from .spec import OLD_FORMATS, SPEC_FORMAT, SweepSpec

#: format 3 (issue 19): the label, exponents and ``decision`` come from :func:`stickslip.motion.regime`
POINT_FORMAT = "stickslip-sweep-point-3"


def write_point(folder: Path, res: dict, key: str) -> Path:
    """``points/<key>-<id>.npz`` with the arrays and a JSON metadata entry, atomically."""
    arrays = {"points": np.asarray(res.get("points", []), float),
              "times": np.asarray(res.get("times", []), float)}
    for name in ("x_end", "exponents", "transverse"):
        if res.get(name) is not None:
            arrays[name] = np.asarray(res[name], float)
    meta = {k: v for k, v in res.items() if k not in arrays and k not in ("points", "times")}
    meta.update(format=POINT_FORMAT, key=key, version=__version__)
    text = dumps(meta)
    path = folder / "points" / f"{key}-{res['id']}.npz"
    write_npz(path, meta=np.array(text), content_hash=np.array(_content_hash(key, text, arrays)), **arrays)
    return path


def _content_hash(key: str, meta_text: str, arrays: dict[str, np.ndarray]) -> str:
    """sha256 of a point's metadata text and arrays (name, dtype, shape, bytes) under the spec ``key``."""
    h = hashlib.sha256(f"{key}\n{meta_text}\n".encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name} {a.dtype.str} {a.shape}\n".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def read_point(path: Path) -> dict:
    """One point file's metadata and arrays; a truncated or foreign file, or one whose content does
    not match its hash (edited), is a FileFormatError."""
    try:
        arrays = read_npz(path)
        text, stored = str(arrays.pop("meta")), str(arrays.pop("content_hash"))
        meta = json.loads(text)
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise FileFormatError(f"{path} is not a sweep point file: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != POINT_FORMAT:
        raise FileFormatError(f"{path} has format {meta.get('format') if isinstance(meta, dict) else None!r}; "
                              f"expected {POINT_FORMAT!r}")
    if stored != _content_hash(str(meta.get("key")), text, arrays):
        raise FileFormatError(f"{path}: its content does not match its hash (edited since it was computed)")
    return {**meta, **arrays}


@contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold an exclusive OS lock on ``folder/.lock`` while a sweep runs there; a second sweep
    into the same folder is refused at once (:func:`~stickslip.support.exclusive_lock`)."""
    make_folder(folder)
    with exclusive_lock(folder / ".lock", f"another sweep is running in {folder} (it holds {folder / '.lock'}); "
                        f"wait for it or use another folder"):
        yield


def read_spec(folder: Path) -> SweepSpec:
    """The spec in ``folder/sweep.json``; one whose stored key does not match its content (edited
    by hand) or with unknown keys is refused."""
    path = folder / "sweep.json"
    try:
        d = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileFormatError(f"{folder} has no sweep.json: not a sweep folder") from None
    except ValueError as exc:
        raise FileFormatError(f"{path} is not a valid sweep spec: {exc}") from None
    old = d.get("format") if isinstance(d, dict) else None
    if isinstance(old, str) and old.startswith("stickslip-sweep-") and old != SPEC_FORMAT:
        raise FileFormatError(f"{path} has format {old!r}, written by an older stickslip "
                              f"{OLD_FORMATS.get(old, 'of another format')}; expected {SPEC_FORMAT!r}: run the sweep "
                              f"into a new folder")
    try:
        spec = SweepSpec.from_dict(d)
    except (ValueError, TypeError, AttributeError) as exc:
        raise FileFormatError(f"{path} is not a valid sweep spec: {exc}") from None
    if d.get("format") != SPEC_FORMAT or d.get("key") != spec.key():
        raise FileFormatError(f"{path} does not match its key (format {d.get('format')!r}, key {d.get('key')!r}, "
                              f"content {spec.key()}): edited by hand or foreign; start a new folder")
    return spec


def prepare_folder(folder: Path, spec: SweepSpec) -> None:
    """Create ``folder`` for ``spec``, or check that it holds the same sweep (to resume it)."""
    path = folder / "sweep.json"
    if path.exists():
        held = read_spec(folder)
        if held.model_hash != spec.model_hash and held.key() == replace(spec, model_hash=held.model_hash).key():
            raise ParameterError(f"{folder} holds this sweep of another model (manifest hash {held.model_hash!r}, "
                                 f"now {spec.model_hash!r}: re-derived since); run it into another output folder")
        if held.key() != spec.key():
            raise ParameterError(f"{folder} holds another sweep (key {read_spec(folder).key()} != {spec.key()}); "
                                 "use the same arguments to resume it, or another output folder")
        return
    (folder / "points").mkdir(parents=True, exist_ok=True)
    write_text(path, dumps(dict(spec.to_dict(), format=SPEC_FORMAT, key=spec.key()), indent=1))


def finished(folder: Path, key: str) -> dict[str, dict]:
    """The readable point files of sweep ``key`` by id; an unreadable or edited one is reported (a
    warning) and left out, so a run computes it again."""
    done = {}
    for f in sorted((folder / "points").glob(f"{key}-*.npz")):
        try:
            r = read_point(f)
        except FileFormatError as exc:
            warnings.warn(f"{exc}; not used: the point is computed again when the sweep runs", stacklevel=2)
            continue
        if r.get("key") == key:
            done[r["id"]] = r
    return done


def log_point(folder: Path, res: dict) -> None:
    """Append one line to ``log.jsonl``: the point's id, worker pid, seconds and error."""
    line = json.dumps({"event": "computed", "id": res["id"], "pid": res.get("pid"),
                       "seconds": round(float(res.get("elapsed", 0.0)), 4),
                       "error": res.get("error"), "time": time.time()}) + "\n"
    with open(folder / "log.jsonl", "a") as fh:  # one short O_APPEND write per point
        fh.write(line)


#: The columns of :meth:`SweepResult.to_dataframe` after the parameters, id and branch; the
#: numeric ones are float64 (NaN where a point has no value).
_NUMERIC = ("amplitude", "sync_error", "lambda1", "lambda_t", "span", "cpu")
_COLUMNS = ("regime", "label", "full_space", *_NUMERIC, "error")


@dataclass
class SweepResult:
    """All finished points of a sweep folder, in spec order; ``missing`` ids not done yet."""

    spec: SweepSpec
    points: list[dict]
    missing: list[str]
    folder: Path | None = None
    computed: int = 0
    seconds: float = 0.0

    @property
    def complete(self) -> bool:
        return not self.missing

    @property
    def failed(self) -> list[dict]:
        return [p for p in self.points if p.get("error")]

    def branch(self, name: str) -> list[dict]:
        return [p for p in self.points if p["branch"] == name]

    def scatter(self, branch: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(parameter, section value) pairs of every point, for a bifurcation diagram."""
        xs, ys = [], []
        for p in self.points:
            if (branch is None or p["branch"] == branch) and not p.get("error"):
                v = np.asarray(p["points"], float)
                xs.append(np.full(v.size, p["values"][self.spec.param]))
                ys.append(v)
        if not xs:
            return np.empty(0), np.empty(0)
        return np.concatenate(xs), np.concatenate(ys)

    def grid(self, field_name: str) -> np.ndarray:
        """A map's field (``lambda1``, ``regime``, ``sync_error``) as a (len(values), len(values2)) array."""
        n1, n2 = len(self.spec.values), len(self.spec.values2)
        obj = field_name == "regime"
        g = np.full((n1, n2), None if obj else np.nan, dtype=object if obj else float)
        for p in self.points:
            i, j = divmod(int(p["index"]), n2)
            g[i, j] = p.get(field_name, None if obj else np.nan)
            if not obj and g[i, j] is None:
                g[i, j] = np.nan
        return g

    def __repr__(self) -> str:
        regimes = ", ".join(f"{k}: {n}" for k, n in sorted(self.summary()["regimes"].items()))
        span = f"{self.spec.param} in [{min(self.spec.values):g}, {max(self.spec.values):g}]"
        return (f"SweepResult({self.spec.kind}, {self.spec.mode}, {span}: {len(self.points)} of "
                f"{len(self.points) + len(self.missing)} points done, {len(self.failed)} failed; {regimes}; "
                f"tau in [{self.spec.t_transient:g}, {self.spec.t_end:g}], h = {self.spec.h:g}; labels by regime(): "
                f"{self.spec.members} members, budget {self.spec.budget:g} tau)")

    def _repr_html_(self) -> str:
        return f"<b>SweepResult</b>: {self!r}".replace("SweepResult(", "(", 1)

    def to_dataframe(self):
        """One row per finished point: the parameter value(s), regime, label, full-space label,
        amplitude, sync error, exponents lambda1 / lambda_t, decision span (tau), CPU seconds (numbers
        as float64, NaN where the decision needed none or the point failed), error (needs the
        optional pandas)."""
        pd = optional_import("pandas")
        rows = [{**p["values"], "id": p["id"], "branch": p["branch"], **{c: p.get(c) for c in _COLUMNS}}
                for p in self.points]
        params = [self.spec.param] + ([self.spec.param2] if self.spec.kind == "map" else [])
        frame = pd.DataFrame(rows, columns=[*params, "id", "branch", *_COLUMNS])
        numeric = [*params, *_NUMERIC]
        frame[numeric] = frame[numeric].astype(float)  # None (not computed, a failed point) -> NaN
        return frame

    def to_xarray(self):
        """The points' fields as an ``xarray.Dataset`` over the point id, numbers as float64 with NaN
        where missing (needs the optional xarray)."""
        return self.to_dataframe().set_index("id").to_xarray()

    def summary(self) -> dict:
        regimes: dict[str, int] = {}
        for p in self.points:
            regimes[p.get("regime", "?")] = regimes.get(p.get("regime", "?"), 0) + 1
        return {"folder": str(self.folder) if self.folder else None, "key": self.spec.key(),
                "kind": self.spec.kind, "mode": self.spec.mode, "param": self.spec.param,
                "n_points": len(self.points) + len(self.missing), "finished": len(self.points),
                "missing": len(self.missing), "failed": [{"id": p["id"], "values": p["values"],
                                                          "error": p["error"]} for p in self.failed],
                "computed_now": self.computed, "seconds": round(self.seconds, 3), "regimes": regimes}


def load_sweep(folder: str | Path) -> SweepResult:
    """Read a sweep folder (finished or not)."""
    folder = Path(folder)
    spec = read_spec(folder)
    return result_of(folder, spec, finished(folder, spec.key()))


def result_of(folder: Path, spec: SweepSpec, done: dict) -> SweepResult:
    """The SweepResult of the points ``done`` (by id), in spec order."""
    order = spec.point_list()
    pts = [done[p["id"]] for p in order if p["id"] in done]
    return SweepResult(spec, pts, [p["id"] for p in order if p["id"] not in done], folder)


