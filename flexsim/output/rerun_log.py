"""Rerun recordings (.rrd) of time runs: the deforming aircraft in 3-D and every time history.

Entity tree: ``world`` (north-east-down, right-handed z down) holds ``world/aircraft`` (a Transform3D per
frame: position R and attitude C_bi^T) with ``world/aircraft/beams`` (every component's deformed elastic
axis, leading and trailing edges as line strips, three per component in the order of the aircraft file) and
``world/aircraft/surfaces`` (one Mesh3D of all lifting surfaces) and, with exact beams, ``world/aircraft/nodes``
(their element nodes as Points3D), and ``world/path`` (the flight path). The geometry comes as numbers from
flexsim.model.geometry (``AircraftGeometry.deformed``): modal components deformed linearly (a + B q), exact beams
(``beam = "exact"``) at their exact, nonlinear section points and nodes. Time histories are five Scalars entities of named
series (SeriesLines names, in this order): ``states`` (the rigid-body states by name), ``elastic``
(``<component>/<dof>``), ``loads`` (``<component>/<output>`` and ``load_factor``, ``alpha``, ``beta``,
``airspeed``, ``altitude``), ``inputs`` (the controls) and ``wind`` (``north``, ``east``, ``down`` at the
reference point), on the ``sim_time`` timeline, each sent as one column chunk (``send_columns``): five chunks,
where one entity per series cost a hundred (and over half of a fast run's time).
Geometry is sent at ``geometry_rate`` frames per second, the scalars at every sample. Written to a temporary
file and renamed, so that a crash leaves no half-written recording.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..atomic import atomic_path

if TYPE_CHECKING:
    from ..model.geometry import AircraftGeometry


def quaternions_xyzw(theta: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of the body-to-inertial rotations C_bi^T for 3-2-1 Euler angles theta
    (n, 3) = (phi, theta, psi): the product q_z(psi) q_y(theta) q_x(phi) of the elementary rotations'
    quaternions (cos a/2, sin a/2 about the axis), written out (vectorized; scipy's Rotation.from_euler gives the
    same to rounding at 15 times the cost)."""
    c, s = np.cos(0.5 * np.asarray(theta, float)).T, np.sin(0.5 * np.asarray(theta, float)).T
    (cf, ct, cp), (sf, st, sp) = c, s
    return np.stack([sf * ct * cp - cf * st * sp, cf * st * cp + sf * ct * sp,
                     cf * ct * sp - sf * st * cp, cf * ct * cp + sf * st * sp], axis=-1)


def state_columns(X: np.ndarray, cols) -> np.ndarray:
    """X[:, cols], as a slice where ``cols`` is one increasing run of columns (the same numbers; a fancy index
    copies the 10,000 rows of a 1 kHz run element by element, four times slower)."""
    cols = np.asarray(cols, int)
    if cols.size and np.array_equal(cols, np.arange(cols[0], cols[0] + cols.size)):
        return X[:, cols[0]:cols[0] + cols.size]
    return X[:, cols]


def column(descriptor, batch, values: np.ndarray, lengths: np.ndarray):
    """A send_columns column of fixed-size vectors (rows of ``values``, ``lengths`` per time index) built as
    one Arrow array: the archetypes' ``columns(...).partition(...)`` convert element by element (most of a
    recording's time)."""
    import pyarrow as pa
    from rerun._baseclasses import ComponentColumn

    flat = pa.array(np.ascontiguousarray(values, np.float32).reshape(-1))
    arr = pa.FixedSizeListArray.from_arrays(flat, type=batch._ARROW_DATATYPE)
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int32)
    return ComponentColumn(descriptor, batch(arr), offsets=offsets)


def strips_column(descriptor, strips: np.ndarray, per_row: int):
    """A send_columns column of line strips of equal length (n, K, 3), ``per_row`` strips per time index."""
    import pyarrow as pa
    import rerun as rr
    from rerun._baseclasses import ComponentColumn

    n, K, _ = strips.shape
    dtype = rr.components.LineStrip3DBatch._ARROW_DATATYPE
    points = pa.FixedSizeListArray.from_arrays(pa.array(np.ascontiguousarray(strips, np.float32).reshape(-1)),
                                               type=dtype.value_type)
    arr = pa.ListArray.from_arrays(pa.array(np.arange(0, n * K + 1, K, dtype=np.int32)), points, type=dtype)
    return ComponentColumn(descriptor, rr.components.LineStrip3DBatch(arr),
                           offsets=np.arange(0, n + 1, per_row, dtype=np.int32))


def write_recording(path: str | Path, history, geometry: "AircraftGeometry", title: str, geometry_rate: float = 50.0,
                    application_id: str = "flexsim", aerodynamics: str | None = None) -> Path:
    """Write the recording of ``history`` with the aircraft's ``geometry`` (flexsim.model.geometry); its "run"
    document names the run's ``aerodynamics`` (the model's aero_model and the step's aero_theory) when given."""
    import pyarrow as pa
    import rerun as rr
    import rerun.blueprint as rrb
    from rerun._baseclasses import ComponentColumn

    path = Path(path)
    lay = geometry.layout
    t = history.t
    X = history.x
    stride = max(1, int(round(1.0 / (geometry_rate * max(t[1] - t[0], 1e-12))))) if t.size > 1 else 1
    frames = np.arange(0, t.size, stride)
    tf = t[frames]
    blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="aircraft"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="loads", name="loads"),
                rrb.TimeSeriesView(origin="states", name="rigid-body states"),
                rrb.TimeSeriesView(origin="elastic", name="elastic coordinates"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
    with atomic_path(path) as tmp:
        # a fixed recording id keeps the file deterministic for the same inputs
        rec = rr.RecordingStream(application_id, recording_id=f"{application_id}-{path.stem}")
        rec.save(str(tmp), default_blueprint=blueprint)
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        status = "complete" if history.complete else f"INCOMPLETE: {history.message}"
        aero = f"\naerodynamics: {aerodynamics}" if aerodynamics else ""
        rec.log("run", rr.TextDocument(f"{title}\n\nmodel: {history.model}{aero}\nstatus: {status}"), static=True)
        time_f = [rr.TimeColumn("sim_time", duration=tf)]
        time_all = [rr.TimeColumn("sim_time", duration=t)]
        # time histories first (most of the data: the sink encodes them while the geometry is made): one entity
        # per group, its series named (one chunk each, not one per series)
        def series(entity: str, values: np.ndarray, names: list[str]) -> None:
            if not names:
                return
            values = pa.array(np.ascontiguousarray(values, np.float64).reshape(-1))  # one copy (rows of samples)
            rec.log(entity, rr.SeriesLines(names=names), static=True)
            rec.send_columns(entity, indexes=time_all, columns=[ComponentColumn(
                rr.Scalars.descriptor_scalars(), rr.components.ScalarBatch(values),  # an Arrow array: not copied again
                offsets=np.arange(0, len(values) + 1, len(names), dtype=np.int32))])

        series("states", state_columns(X, lay.rigid), [lay.names[i] for i in lay.rigid])
        q_cols = [i for name in geometry.dofs for i in lay.component_q[name]]
        series("elastic", state_columns(X, q_cols), [f"{name}/{d}" for name, dofs in geometry.dofs.items()
                                                     for d in dofs])
        series("loads", history.y, [name.replace(".", "/") for name in history.output_names])
        series("inputs", history.u, list(history.control_names))
        series("wind", history.wind, ["north", "east", "down"])
        # rigid-body motion of the aircraft frame
        Xf = X[frames]
        R = Xf[:, lay.groups["R"]]
        quats = quaternions_xyzw(Xf[:, lay.groups["Theta"]])
        nf = frames.size
        rec.send_columns("world/aircraft", indexes=time_f, columns=[
            column(rr.Transform3D.descriptor_translation(), rr.components.Translation3DBatch, R, np.ones(nf, int)),
            column(rr.Transform3D.descriptor_quaternion(), rr.components.RotationQuatBatch, quats, np.ones(nf, int))])
        rec.log("world/path", rr.LineStrips3D([X[:, lay.groups["R"]]]), static=True)
        # the drawn geometry at the frames (numbers from flexsim.model.geometry: modal components a + B q,
        # exact beams their exact section points and nodes); every component's lines in one entity, every
        # lifting surface in one mesh, the exact beams' nodes in one point cloud (a chunk each)
        log_geometry(rec, time_f, geometry.deformed(Xf))
        rec.disconnect()  # flushes the file sink and writes its footer
    return path


def log_geometry(rec, time_f, geo) -> None:
    """The deformed geometry ``geo`` (flexsim.model.geometry.DeformedGeometry, body axes, one row per frame of
    the time column ``time_f``) as ``world/aircraft/beams`` (line strips), ``world/aircraft/surfaces`` (a mesh
    of the lifting components' LE and TE) and ``world/aircraft/nodes`` (the exact beams' element nodes)."""
    import rerun as rr

    lines = geo.lines
    nf, per_frame = lines.shape[:2]
    if per_frame:
        K = lines.shape[2]
        rec.send_columns("world/aircraft/beams", indexes=time_f, columns=[
            strips_column(rr.LineStrips3D.descriptor_strips(), lines.reshape(nf * per_frame, K, 3), per_frame)])
        lifting = [c for c, lift in enumerate(geo.lifting) if lift]
        if lifting:
            verts = np.concatenate([np.concatenate([lines[:, 3 * c], lines[:, 3 * c + 2]], axis=1) for c in lifting],
                                   axis=1)
            rec.log("world/aircraft/surfaces", rr.Mesh3D.from_fields(
                triangle_indices=surface_triangles(len(lifting), K), albedo_factor=[0.55, 0.65, 0.85, 0.8]),
                static=True)
            rec.send_columns("world/aircraft/surfaces", indexes=time_f, columns=[
                column(rr.Mesh3D.descriptor_vertex_positions(), rr.components.Position3DBatch,
                       verts.reshape(-1, 3), np.full(nf, verts.shape[1]))])
    N = geo.nodes.shape[1]
    if N:
        rec.send_columns("world/aircraft/nodes", indexes=time_f, columns=[
            column(rr.Points3D.descriptor_positions(), rr.components.Position3DBatch, geo.nodes.reshape(-1, 3),
                   np.full(nf, N))])


def surface_triangles(n_surfaces: int, K: int) -> np.ndarray:
    """(2 n_surfaces (K - 1), 3) vertex indices: surface c's LE points o..o+K-1 and TE points o+K..o+2K-1
    (o = 2 K c) joined station by station, two triangles per panel, (k, k+1, K+k) and (k+1, K+k+1, K+k)."""
    k = np.arange(K - 1)
    o = (2 * K * np.arange(n_surfaces))[:, None]
    first = np.stack([o + k, o + k + 1, o + K + k], axis=-1)
    second = np.stack([o + k + 1, o + K + k + 1, o + K + k], axis=-1)
    return np.stack([first, second], axis=2).reshape(-1, 3).astype(np.uint32)


def write_arrays(path: str | Path, history) -> Path:
    """The histories as NPZ: t, x, y, u, wind and the names of their columns."""
    path = Path(path)
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, t=history.t, x=history.x, y=history.y, u=history.u, wind=history.wind,
                     state_names=np.array(history.state_names), output_names=np.array(history.output_names),
                     control_names=np.array(history.control_names), complete=history.complete,
                     message=history.message)
    return path
