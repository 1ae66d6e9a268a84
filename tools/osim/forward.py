#!/usr/bin/env python3
"""OpenSim's forward simulation of an exported model under constant excitations, for the
cross-check tests (crates/jump-osim/tests).

    forward.py MODEL.osim EXCITATIONS.json T_END DT OUT.json

EXCITATIONS.json is an object {muscle name: excitation}. The model starts from its default
coordinates at rest, its muscles equilibrated at those excitations (Model.equilibrateMuscles),
and is integrated to T_END (Runge-Kutta-Merson, accuracy 1e-8) by a PrescribedController of
constant functions. Writes {"time": [...], "coordinates": {name: [...]}} sampled every DT s to
OUT.json (OpenSim's log goes to stdout). Needs a Python with the `opensim` package (4.6).
"""

import json
import sys

import opensim as osim


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    model = osim.Model(sys.argv[1])
    with open(sys.argv[2]) as f:
        excitations = json.load(f)
    t_end, dt = float(sys.argv[3]), float(sys.argv[4])
    controller = osim.PrescribedController()
    controller.setName("constant_excitations")
    for i in range(model.getMuscles().getSize()):
        mu = model.getMuscles().get(i)
        controller.addActuator(mu)
        controller.prescribeControlForActuator(mu.getName(), osim.Constant(excitations[mu.getName()]))
    model.addController(controller)
    state = model.initSystem()
    model.equilibrateMuscles(state)
    coords = [model.getCoordinateSet().get(i) for i in range(model.getNumCoordinates())]
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(1e-8)
    state.setTime(0.0)
    manager.initialize(state)
    out = {"time": [0.0], "coordinates": {c.getName(): [c.getValue(state)] for c in coords}}
    steps = int(round(t_end / dt))
    for k in range(1, steps + 1):
        state = manager.integrate(k * dt)
        out["time"].append(state.getTime())
        for c in coords:
            out["coordinates"][c.getName()].append(c.getValue(state))
    with open(sys.argv[5], "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
