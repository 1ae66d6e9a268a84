#!/usr/bin/env python3
"""OpenSim 4.6's HuntCrossleyForce on one body: a puck with contact spheres, thrown onto the
ground, for the compliant-ground cross-check (crates/strand-sim/tests/compliant_ground.rs).

Usage: python hunt_crossley_drop.py CASE.json OUT.json

CASE.json: {"mass", "inertia", "position": [x, y], "angle", "velocity": [vx, vy, omega],
"stiffness", "dissipation", "static_friction", "dynamic_friction", "viscous_friction",
"transition_velocity", "spheres": [{"centre": [x, y], "radius"}], "duration", "step"}
(SI units; the puck moves in the plane: OpenSim's PlanarJoint, x, y and the rotation about z).
OUT.json: {"time": [...], "x": [...], "y": [...], "angle": [...]}, the body's centre of mass
sampled every "step" s, integrated with OpenSim's default integrator at accuracy 1e-9.
"""

import json
import sys

import opensim as osim

osim.Logger.setLevelString("error")


def main():
    case = json.load(open(sys.argv[1]))
    model = osim.Model()
    model.setName("puck")
    model.setGravity(osim.Vec3(0, -9.80665, 0))
    body = osim.Body("puck", case["mass"], osim.Vec3(0), osim.Inertia(1.0, 1.0, case["inertia"]))
    model.addBody(body)
    joint = osim.PlanarJoint("free", model.getGround(), osim.Vec3(0), osim.Vec3(0), body, osim.Vec3(0),
                             osim.Vec3(0))
    model.addJoint(joint)
    ground = osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -1.5707963267948966), model.getGround(),
                                   "platform")
    model.addContactGeometry(ground)
    force = osim.HuntCrossleyForce()
    force.setName("contact")
    force.addGeometry("platform")
    for k, s in enumerate(case["spheres"]):
        name = f"sphere{k}"
        c = s["centre"]
        model.addContactGeometry(osim.ContactSphere(s["radius"], osim.Vec3(c[0], c[1], 0), body, name))
        force.addGeometry(name)
    force.setStiffness(case["stiffness"])
    force.setDissipation(case["dissipation"])
    force.setStaticFriction(case["static_friction"])
    force.setDynamicFriction(case["dynamic_friction"])
    force.setViscousFriction(case["viscous_friction"])
    force.setTransitionVelocity(case["transition_velocity"])
    model.addForce(force)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    rz, tx, ty = coords.get(0), coords.get(1), coords.get(2)
    rz.setValue(state, case["angle"])
    tx.setValue(state, case["position"][0])
    ty.setValue(state, case["position"][1])
    v = case["velocity"]
    rz.setSpeedValue(state, v[2])
    tx.setSpeedValue(state, v[0])
    ty.setSpeedValue(state, v[1])
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-9)
    manager.initialize(state)
    out = {"time": [], "x": [], "y": [], "angle": []}
    n = int(round(case["duration"] / case["step"]))
    for i in range(n + 1):
        t = i * case["step"]
        if i > 0:
            state = manager.integrate(t)
        model.realizePosition(state)
        out["time"].append(t)
        out["x"].append(tx.getValue(state))
        out["y"].append(ty.getValue(state))
        out["angle"].append(rz.getValue(state))
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
