#!/usr/bin/env python3
"""OpenSim's reading of an exported model, for the cross-check tests (crates/jump-osim/tests).

    crosscheck.py MODEL.osim POSES.json OUT.json [--planar]

POSES.json is a list of poses, each an object {coordinate name: value} (rad, m); coordinates
not named keep the model's default. Writes one JSON object to OUT.json (OpenSim's log goes
to stdout):

    {"coordinates": [names], "muscles": [names],
     "default_bodies": {body: [x, y, theta]},        # the default pose's body frames
     "poses": [{"length": {muscle: m},
                "moment_arm": {muscle: {coordinate: m}},
                "isometric_force": {muscle: N},
                "normalized_fiber_length": {muscle: l~}}]}  # at that equilibrium

The length is Muscle.getLength, the moment arm Muscle.computeMomentArm(state, coordinate)
(OpenSim's -dL/dq), and the isometric force the tendon force at activation 1 after
Muscle.computeEquilibrium (what Model.equilibrateMuscles does, muscle by muscle), all speeds
zero; null where OpenSim finds no equilibrium. With --planar every path point's and joint
frame's z is set to 0 first (the model projected into the plane, as `jump import` read it
before path points kept their z). Needs a Python with the `opensim` package (4.6).
"""

import json
import sys

import opensim as osim


def body_frames(model, state):
    out = {}
    for body in model.getBodySet():
        p = body.getPositionInGround(state)
        r = body.getTransformInGround(state).R().convertRotationToBodyFixedXYZ()
        out[body.getName()] = [p.get(0), p.get(1), r.get(2)]
    return out


def planarize(model):
    """Every path point's and joint frame's z set to 0 (a MovingPathPoint's z function made the
    constant 0; a CustomJoint's z translation too)."""
    for i in range(model.getMuscles().getSize()):
        points = model.getMuscles().get(i).getGeometryPath().updPathPointSet()
        for k in range(points.getSize()):
            moving = osim.MovingPathPoint.safeDownCast(points.get(k))
            if moving is not None:
                moving.set_z_location(osim.Constant(0.0))
                continue
            point = osim.PathPoint.safeDownCast(points.get(k))
            loc = point.get_location()
            point.set_location(osim.Vec3(loc.get(0), loc.get(1), 0.0))
    for j in range(model.getJointSet().getSize()):
        joint = model.getJointSet().get(j)
        f = 0
        while True:
            try:
                frame = joint.upd_frames(f)
            except (IndexError, RuntimeError):
                break
            t = frame.get_translation()
            frame.set_translation(osim.Vec3(t.get(0), t.get(1), 0.0))
            f += 1
        custom = osim.CustomJoint.safeDownCast(joint)
        if custom is not None:
            axis = custom.getSpatialTransform().updTransformAxis(5)
            axis.set_function(osim.Constant(0.0))


def main():
    if len(sys.argv) not in (4, 5) or (len(sys.argv) == 5 and sys.argv[4] != "--planar"):
        sys.exit(__doc__)
    model = osim.Model(sys.argv[1])
    if len(sys.argv) == 5:
        planarize(model)
    with open(sys.argv[2]) as f:
        poses = json.load(f)
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    # Activation as a state of its own, so that it can be set to 1 for the isometric force
    # (the exported muscles of a model without activation dynamics ignore it).
    for mu in muscles:
        mu.set_ignore_activation_dynamics(False)
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
    model.realizePosition(state)
    out = {
        "coordinates": [c.getName() for c in coords],
        "muscles": [mu.getName() for mu in muscles],
        "default_bodies": body_frames(model, state),
        "poses": [],
    }
    for pose in poses:
        for c in coords:
            c.setValue(state, pose.get(c.getName(), c.getDefaultValue()), False)
            c.setSpeedValue(state, 0.0)
        model.realizePosition(state)
        lengths, arms, forces, fibres = {}, {}, {}, {}
        for mu in muscles:
            lengths[mu.getName()] = mu.getLength(state)
            arms[mu.getName()] = {c.getName(): mu.computeMomentArm(state, c) for c in coords}
        for mu in muscles:
            mu.setActivation(state, 1.0)
        for mu in muscles:
            # One muscle at a time, so that one OpenSim cannot equilibrate (a
            # DeGrooteFregly2016Muscle beyond 5 F_max, its solver's bracket) is null alone.
            try:
                mu.computeEquilibrium(state)
                forces[mu.getName()] = None
            except RuntimeError:
                forces[mu.getName()] = "no equilibrium"
        model.realizeDynamics(state)
        for mu in muscles:
            if forces[mu.getName()] is None:
                forces[mu.getName()] = mu.getTendonForce(state)
                fibres[mu.getName()] = mu.getNormalizedFiberLength(state)
            else:
                forces[mu.getName()] = None
                fibres[mu.getName()] = None
        out["poses"].append(
            {
                "length": lengths,
                "moment_arm": arms,
                "isometric_force": forces,
                "normalized_fiber_length": fibres,
            }
        )
    with open(sys.argv[3], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
