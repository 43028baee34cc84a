"""OpenSim's inverse kinematics as a peer: the offline gold standard users reach for (Delp et al.,
"OpenSim", IEEE TBME 2007; Seth et al., PLoS Comput Biol 2018), through its Python wheel when it
is installed (``pip install opensim``).

The model is built in code for one arm of a Kinect v2 skeleton: a torso on a free joint, carrying
markers at the tracker's spine and left shoulder; an upper arm on a ball shoulder; a forearm on a
pinned elbow whose flexion is limited to ELBOW_FLEXION_RANGE_RAD. Markers sit at the tracker's
right shoulder, elbow and wrist, the segments as long as the recording's median bone lengths.
Each frame, ``InverseKinematicsSolver.track`` fits the model to the tracker's markers (weighted
least squares, from the previous frame's solution); the model's marker positions are the
stream's right arm, and the other joints stay as tracked.
"""

from __future__ import annotations

import importlib.util
import math
import time
from typing import List

import numpy as np

ARM = ("ShoulderRight", "ElbowRight", "WristRight")
TORSO = ("SpineBase", "SpineMid", "SpineShoulder", "ShoulderLeft")
# Elbow flexion from straight to the human limit of about 150 degrees.
ELBOW_FLEXION_RANGE_RAD = (0.0, math.radians(150.0))
# The solver's convergence tolerance (OpenSim's IK tool default is 1e-5).
ACCURACY = 1e-5
DESCRIPTION = ("OpenSim inverse kinematics of the right arm (torso free joint, ball shoulder, pinned elbow "
               "0-150 deg), the other joints as tracked")


def available() -> bool:
    """Whether the opensim wheel is installed."""
    return importlib.util.find_spec("opensim") is not None


class ArmIK:
    """OpenSim's IK of one recording's right arm (a kinect_v2 layout), ready to run passes."""

    def __init__(self, recording) -> None:
        import opensim

        names = list(recording.joint_names)
        missing = [n for n in TORSO + ARM if n not in names]
        if missing:
            raise ValueError(f"recording: OpenSim's arm model needs the Kinect v2 joints {missing}")
        self._osim = opensim
        self._recording = recording
        self._columns = {n: names.index(n) for n in TORSO + ARM}
        x = recording.positions_m
        complete = np.isfinite(x[:, list(self._columns.values())]).all(axis=(1, 2))
        if not complete.any():
            raise ValueError("recording: no frame has every joint of OpenSim's arm model")
        first = x[int(np.argmax(complete))]

        def at(name):
            return first[self._columns[name]]

        def length(a, b):
            return float(np.nanmedian(np.linalg.norm(x[:, self._columns[b]] - x[:, self._columns[a]], axis=1)))

        upper_m, fore_m = length("ShoulderRight", "ElbowRight"), length("ElbowRight", "WristRight")
        origin = at("SpineShoulder")
        model = opensim.Model()
        model.setName("kinfilter_right_arm")

        def body(name, mass_kg):
            b = opensim.Body(name, mass_kg, opensim.Vec3(0), opensim.Inertia(0.01, 0.01, 0.01))
            model.addBody(b)
            return b

        def vec(v):
            return opensim.Vec3(*(float(c) for c in v))

        torso, upper, fore = body("torso", 20.0), body("upper_arm", 2.0), body("forearm", 1.0)
        zero = opensim.Vec3(0)
        model.addJoint(opensim.FreeJoint("torso_free", model.getGround(), vec(origin), zero, torso, zero, zero))
        model.addJoint(opensim.BallJoint("shoulder", torso, vec(at("ShoulderRight") - origin), zero, upper, zero, zero))
        elbow = opensim.PinJoint("elbow", upper, opensim.Vec3(0, -upper_m, 0), zero, fore, zero, zero)
        model.addJoint(elbow)
        flexion = elbow.upd_coordinates(0)
        flexion.setRangeMin(ELBOW_FLEXION_RANGE_RAD[0])
        flexion.setRangeMax(ELBOW_FLEXION_RANGE_RAD[1])
        flexion.set_clamped(True)
        flexion.setDefaultValue(sum(ELBOW_FLEXION_RANGE_RAD) / 2)
        for name in TORSO:
            model.addMarker(opensim.Marker(name, torso, vec(at(name) - origin)))
        model.addMarker(opensim.Marker("ShoulderRight", upper, zero))
        model.addMarker(opensim.Marker("ElbowRight", fore, zero))
        model.addMarker(opensim.Marker("WristRight", fore, opensim.Vec3(0, -fore_m, 0)))
        self._state = model.initSystem()
        self._model = model
        table = opensim.TimeSeriesTableVec3()
        labels = list(TORSO + ARM)
        table.setColumnLabels(labels)
        for k, t_s in enumerate(recording.timestamps_s):
            row = opensim.RowVectorVec3(len(labels))
            for i, name in enumerate(labels):
                row[i] = vec(x[k, self._columns[name]])  # NaN: a missing marker, which IK leaves out
            table.appendRow(float(t_s), row)
        self._solver = opensim.InverseKinematicsSolver(
            model, opensim.MarkersReference(table, opensim.SetMarkerWeights()),
            opensim.SimTKArrayCoordinateReference(), math.inf)
        self._solver.setAccuracy(ACCURACY)

    def run(self) -> tuple:
        """One pass: (positions (T, J, 3) with the model's right arm, per-frame ns of ``track``).
        Assembling the model at the first frame is setup, not timed."""
        t = self._recording.timestamps_s
        out = np.array(self._recording.positions_m, dtype=np.float64)
        markers = self._model.getMarkerSet()
        frame_ns: List[float] = []
        self._state.setTime(float(t[0]))
        self._solver.assemble(self._state)
        for k, t_s in enumerate(t):
            start = time.perf_counter_ns()
            self._state.setTime(float(t_s))
            self._solver.track(self._state)
            frame_ns.append(float(time.perf_counter_ns() - start))
            self._model.realizePosition(self._state)
            for name in ARM:
                p = markers.get(name).getLocationInGround(self._state)
                out[k, self._columns[name]] = (p.get(0), p.get(1), p.get(2))
        return out, frame_ns
