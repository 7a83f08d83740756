"""The G1 model from mujoco-menagerie and the decimated visual meshes used for fast CPU rendering.

Decimated meshes are computed once (weld vertices, then quadric decimation with fast-simplification)
and cached on disk as ``.npz`` files under ``<cache>/meshes/`` keyed by a hash of the source STL
bytes and the decimation settings; files are written under a temporary name and renamed, so parallel
workers never read a partial file. Collision meshes are never changed.
"""

from __future__ import annotations

import hashlib
import os
import struct
import tempfile
from pathlib import Path

import numpy as np

from vla.errors import VLAError

MENAGERIE_ROBOT = "unitree_g1"
MENAGERIE_MODEL = "g1_with_hands"
_DECIMATE_VERSION = 2  # bump when the decimation procedure changes (invalidates the cache)


def _default_menagerie_root() -> None:
    """Point MENAGERIE_ROOT at ``../shared/menagerie`` beside the repository when unset and present."""
    if os.environ.get("MENAGERIE_ROOT"):
        return
    candidate = Path(__file__).resolve().parents[3] / "shared" / "menagerie"
    if (candidate / MENAGERIE_ROBOT).is_dir():
        os.environ["MENAGERIE_ROOT"] = str(candidate)


def load_g1_spec():
    """The G1 with Dex3-1 hands as a fresh ``mujoco.MjSpec`` (through the mujoco-menagerie package;
    offline when ``MENAGERIE_ROOT`` names a local checkout)."""
    _default_menagerie_root()
    try:
        import mujoco_menagerie

        return mujoco_menagerie.get(MENAGERIE_ROBOT).spec(MENAGERIE_MODEL)
    except Exception as e:  # noqa: BLE001 - any failure here is an installation problem
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise VLAError(
            f"could not load {MENAGERIE_ROBOT}/{MENAGERIE_MODEL} from mujoco-menagerie ({msg}); "
            "set MENAGERIE_ROOT to a local menagerie checkout or allow the download"
        ) from None


def mesh_path(spec, mesh) -> Path:
    """Absolute path of a spec mesh's source file."""
    p = Path(mesh.file)
    if p.is_absolute():
        return p
    return Path(spec.modelfiledir) / (spec.meshdir or "") / p


def read_stl(path: Path) -> np.ndarray:
    """Triangles of a binary or ASCII STL file, float64 (n, 3, 3), in the file's units (m here)."""
    raw = path.read_bytes()
    if len(raw) >= 84:
        (n,) = struct.unpack("<I", raw[80:84])
        if len(raw) == 84 + 50 * n:
            rec = np.frombuffer(
                raw, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), offset=84
            )
            return rec["v"].astype(np.float64)
    text = raw.decode("ascii", errors="replace").split()
    vals = [float(text[i + 1 + k]) for i, t in enumerate(text) if t == "vertex" for k in range(3)]
    return np.asarray(vals, dtype=np.float64).reshape(-1, 3, 3)


def weld(tris: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Merge vertices closer than ``tolerance`` (m; clusters of points linked by such distances) and drop
    the faces that become degenerate. STL files store loose triangles; unwelded, decimation stalls.

    Returns (vertices (n, 3) float64, faces (m, 3) int64)."""
    pts = tris.reshape(-1, 3)
    uniq, inverse = np.unique(pts, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    labels = np.arange(len(uniq))
    if tolerance > 0 and len(uniq) > 1:
        try:
            from scipy.sparse import coo_matrix
            from scipy.sparse.csgraph import connected_components
            from scipy.spatial import cKDTree

            pairs = cKDTree(uniq).query_pairs(tolerance, output_type="ndarray")
            if len(pairs):
                graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(uniq),) * 2)
                _, labels = connected_components(graph, directed=False)
        except ImportError:  # without scipy: snap to a grid of the tolerance
            _, labels = np.unique(np.round(uniq / tolerance).astype(np.int64), axis=0, return_inverse=True)
            labels = labels.reshape(-1)
    n = int(labels.max()) + 1
    verts = np.zeros((n, 3))
    verts[labels] = uniq
    faces = labels[inverse].reshape(-1, 3)
    ok = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return verts, faces[ok]


def decimate(
    tris: np.ndarray, ratio: float, min_faces: int, tolerance: float
) -> tuple[np.ndarray, np.ndarray]:
    """Weld, then decimate to about ``ratio`` of the faces (never below ``min_faces``).

    Returns (vertices float32 (n, 3), faces int32 (m, 3))."""
    import fast_simplification

    verts, faces = weld(tris, tolerance)
    target = max(int(min_faces), int(round(ratio * len(tris))))
    if target < len(faces):
        verts, faces = fast_simplification.simplify(verts, faces.astype(np.int32), target_count=target)
    return np.asarray(verts, dtype=np.float32), np.asarray(faces, dtype=np.int32)


def _atomic_save_npz(path: Path, **arrays: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def decimated_mesh(
    source: Path, ratio: float, min_faces: int, tolerance: float, cache: Path
) -> tuple[np.ndarray, np.ndarray]:
    """The decimated (vertices, faces) of ``source``, from the cache or computed and cached."""
    digest = hashlib.sha256(source.read_bytes()).hexdigest()[:24]
    key = f"{digest}_r{ratio:.4f}_m{min_faces}_w{tolerance:.1e}_v{_DECIMATE_VERSION}"
    path = cache / "meshes" / f"{source.stem}_{key}.npz"
    if path.is_file():
        try:
            with np.load(path, allow_pickle=False) as z:
                return z["vert"], z["face"]
        except (OSError, ValueError, KeyError):
            pass  # corrupt cache entry: recompute and replace it
    verts, faces = decimate(read_stl(source), ratio, min_faces, tolerance)
    _atomic_save_npz(path, vert=verts, face=faces)
    return verts, faces
