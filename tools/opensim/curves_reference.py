#!/usr/bin/env python3
"""OpenSim 4.x's muscle curves and fibre-tendon equilibria at given points, for
crates/strand-sim/tests/opensim_curves.rs (which runs this script and compares).

Reads one JSON object on stdin:

    {"millard": {"active": [l...], "passive": [l...], "velocity": [v...],
                 "tendon": {"strain": e0, "x": [normalised tendon length...]}},
     "millard_shaped": [{"shape": {MillardCurvesSpec's nine properties}, "active": [l...],
                         "passive": [l...]}, ...],
     "degroote": {"active": [...], "passive": [...], "velocity": [...],
                  "tendon": {"strain": e0, "x": [...]}},
     "isometric_rise": [{"max_force": N, "optimal_length": m, "slack_length": m,
                         "tendon_strain": e0, "pennation": rad, "mtu_length": m,
                         "tau_act": s, "tau_deact": s, "shape": {...} (optional),
                         "times": [s...]}, ...],
     "equilibrium": [{"curves": "millard2012" | "degroote2016", "max_force": N,
                      "optimal_length": m, "slack_length": m, "tendon_strain": e0,
                      "mtu_length": m, "activation": a, "pennation": rad (optional),
                      "rigid": bool (optional: ignore tendon compliance)}, ...],
     "thelen_states": [{"max_force": N, "optimal_length": m, "slack_length": m,
                        "tendon_strain": e0, "max_velocity": L_opt/s, "shape": {OpenSim's
                        Thelen2003Muscle property: value, ...}, "states": [[mtu length m,
                        fibre length m, activation], ...]}, ...],
     "thelen_rise": [{as isometric_rise, plus "initial_activation" and "excitation"}, ...]}
    ("isometric_rise" cases may also give "minimum_activation", "initial_activation" and
    "excitation": Millard's floor on the activation.)

and writes, as the last line of stdout, {"millard": {"active": {"value": [...], "slope": [...]}, ...}, "degroote": ...,
"equilibrium": [{"fiber_length": m, "tendon_force": N}, ...], "version": "4.6"} on stdout.
Slopes are OpenSim's own analytic derivatives (calcDerivative(x, 1), or DeGroote's
calc...Derivative); De Groote's force-velocity curve has none in OpenSim (null).
"""
import json
import sys

import opensim as osim


def millard_muscle(e0=None):
    """A default Millard2012EquilibriumMuscle, finalised: its damped model sets the active
    force-length curve's minimum value to 0, and these are the curves it then uses."""
    m = osim.Millard2012EquilibriumMuscle()
    if e0 is not None:
        tendon = osim.TendonForceLengthCurve()
        tendon.setStrainAtOneNormForce(e0)
        m.setTendonForceLengthCurve(tendon)
    m.finalizeFromProperties()
    return m


def millard_curves(q):
    out = {}
    m = millard_muscle()
    curves = {
        "active": m.getActiveForceLengthCurve(),
        "passive": m.getFiberForceLengthCurve(),
        "velocity": m.getForceVelocityCurve(),
    }
    for key, curve in curves.items():
        xs = q.get(key, [])
        out[key] = {
            "value": [curve.calcValue(x) for x in xs],
            "slope": [curve.calcDerivative(x, 1) for x in xs],
        }
    if "passive_integral" in q:
        c = m.getFiberForceLengthCurve()
        out["passive_integral"] = {"value": [c.calcIntegral(x) for x in q["passive_integral"]]}
    t = q.get("tendon")
    if t:
        tm = millard_muscle(t["strain"])  # kept alive: the curve is a reference into it
        curve = tm.getTendonForceLengthCurve()
        out["tendon"] = {
            "value": [curve.calcValue(x) for x in t["x"]],
            "slope": [curve.calcDerivative(x, 1) for x in t["x"]],
            "integral": [curve.calcIntegral(x) for x in t["x"]],
        }
    return out


def millard_shaped(q):
    """Millard's active and passive force-length curves of a given shape, built as OpenSim's
    ActiveForceLengthCurve (floor 0, as the damped muscle model sets it) and
    FiberForceLengthCurve build them from those properties."""
    s = q["shape"]
    active = osim.ActiveForceLengthCurve(s["min_norm_active_fiber_length"],
                                         s["transition_norm_fiber_length"],
                                         s["max_norm_active_fiber_length"],
                                         s["shallow_ascending_slope"], 0.0)
    passive = osim.FiberForceLengthCurve(s["strain_at_zero_force"], s["strain_at_one_norm_force"],
                                         s["stiffness_at_low_force"],
                                         s["stiffness_at_one_norm_force"], s["curviness"])
    return {
        "active": {"value": [active.calcValue(x) for x in q["active"]],
                   "slope": [active.calcDerivative(x, 1) for x in q["active"]]},
        "passive": {"value": [passive.calcValue(x) for x in q["passive"]],
                    "slope": [passive.calcDerivative(x, 1) for x in q["passive"]]},
    }


def slider_model():
    """A model without gravity whose one body slides along x from the ground: the slider's
    coordinate is the musculotendon length of a muscle from the ground's origin to the body's
    ([`attach`]). The model, the body and the slider joint."""
    model = osim.Model()
    model.setGravity(osim.Vec3(0))
    body = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    model.addBody(body)
    joint = osim.SliderJoint("s", model.getGround(), body)
    model.addJoint(joint)
    return model, body, joint


def attach(model, body, mus):
    """The muscle `mus` from the ground's origin to `body`'s, added to the model."""
    mus.addNewPathPoint("o", model.getGround(), osim.Vec3(0))
    mus.addNewPathPoint("i", body, osim.Vec3(0))
    model.addForce(mus)


def isometric_rise(case):
    """A Millard muscle (fibre damping 0.1, minimum activation 0 or the case's
    "minimum_activation") held at a fixed musculotendon length (a locked slider), equilibrated
    at activation 0 (or "initial_activation"), then excited fully (or at "excitation") from
    t = 0: its tendon force at the given times (Runge-Kutta-Merson, accuracy 1e-8)."""
    model, body, joint = slider_model()
    mus = osim.Millard2012EquilibriumMuscle("m", case["max_force"], case["optimal_length"],
                                           case["slack_length"], case["pennation"])
    mus.set_minimum_activation(case.get("minimum_activation", 0.0))
    mus.set_default_activation(case.get("initial_activation", 0.0))
    mus.set_fiber_damping(0.1)
    mus.set_activation_time_constant(case["tau_act"])
    mus.set_deactivation_time_constant(case["tau_deact"])
    tendon = osim.TendonForceLengthCurve()
    tendon.setStrainAtOneNormForce(case["tendon_strain"])
    mus.setTendonForceLengthCurve(tendon)
    shape = case.get("shape")
    if shape:
        mus.setActiveForceLengthCurve(osim.ActiveForceLengthCurve(
            shape["min_norm_active_fiber_length"], shape["transition_norm_fiber_length"],
            shape["max_norm_active_fiber_length"], shape["shallow_ascending_slope"], 0.0))
        mus.setFiberForceLengthCurve(osim.FiberForceLengthCurve(
            shape["strain_at_zero_force"], shape["strain_at_one_norm_force"],
            shape["stiffness_at_low_force"], shape["stiffness_at_one_norm_force"],
            shape["curviness"]))
    attach(model, body, mus)
    controller = osim.PrescribedController()
    controller.addActuator(mus)
    controller.prescribeControlForActuator("m", osim.Constant(case.get("excitation", 1.0)))
    model.addController(controller)
    return held_tendon_forces(model, joint, case)


def held_tendon_forces(model, joint, case):
    """The model's muscle "m" held at the musculotendon length case["mtu_length"] (its slider
    locked), equilibrated, then simulated (Runge-Kutta-Merson, accuracy 1e-8): its tendon force
    at case["times"]."""
    state = model.initSystem()
    coord = joint.updCoordinate()
    coord.setValue(state, case["mtu_length"])
    coord.setLocked(state, True)
    model.equilibrateMuscles(state)
    m = osim.Muscle.safeDownCast(model.getForceSet().get("m"))
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(1e-8)
    state.setTime(0.0)
    manager.initialize(state)
    out = []
    for t in case["times"]:
        if t > 0.0:
            state = manager.integrate(t)
        model.realizeDynamics(state)
        out.append(m.getTendonForce(state))
    return {"tendon_force": out}


def thelen_muscle(case):
    """A Thelen2003Muscle between the ground and a body on a slider along x (the slider's
    coordinate is the musculotendon length); the model, the slider's joint and the muscle."""
    model, body, joint = slider_model()
    mus = osim.Thelen2003Muscle("m", case["max_force"], case["optimal_length"],
                                case["slack_length"], case.get("pennation", 0.0))
    mus.set_FmaxTendonStrain(case["tendon_strain"])
    mus.set_max_contraction_velocity(case.get("max_velocity", 10.0))
    for prop, value in case.get("shape", {}).items():
        getattr(mus, "set_" + prop)(value)
    attach(model, body, mus)
    return model, joint, mus


def thelen_states(case):
    """At each (musculotendon length, fibre length, activation): OpenSim's active and passive
    force-length multipliers, tendon force, and the normalised fibre velocity its equilibrium
    gives (Thelen's force-velocity relation inverted), with the force-velocity multiplier."""
    model, joint, _ = thelen_muscle(case)
    state = model.initSystem()
    mus = osim.Thelen2003Muscle.safeDownCast(model.updForceSet().get("m"))
    out = {k: [] for k in ("active", "passive", "tendon_force", "norm_fiber_velocity", "fv")}
    for length, fibre, act in case["states"]:
        joint.updCoordinate().setValue(state, length)
        mus.setActivation(state, act)
        mus.setFiberLength(state, fibre)
        model.realizeDynamics(state)
        out["active"].append(mus.getActiveForceLengthMultiplier(state))
        out["passive"].append(mus.getPassiveForceMultiplier(state))
        out["tendon_force"].append(mus.getTendonForce(state))
        out["norm_fiber_velocity"].append(mus.getNormalizedFiberVelocity(state))
        out["fv"].append(mus.getForceVelocityMultiplier(state))
    return out


def thelen_rise(case):
    """A Thelen muscle held at a fixed musculotendon length, equilibrated at its initial
    activation, then excited at a constant level from t = 0: its tendon force at the given
    times (Runge-Kutta-Merson, accuracy 1e-8)."""
    model, joint, mus = thelen_muscle(case)
    mus.set_default_activation(case["initial_activation"])
    mus.set_activation_time_constant(case["tau_act"])
    mus.set_deactivation_time_constant(case["tau_deact"])
    controller = osim.PrescribedController()
    controller.addActuator(mus)
    controller.prescribeControlForActuator("m", osim.Constant(case["excitation"]))
    model.addController(controller)
    return held_tendon_forces(model, joint, case)


def degroote_curves(q):
    m = osim.DeGrooteFregly2016Muscle()
    out = {
        "active": {
            "value": [m.calcActiveForceLengthMultiplier(x) for x in q.get("active", [])],
            "slope": [m.calcActiveForceLengthMultiplierDerivative(x) for x in q.get("active", [])],
        },
        "passive": {
            "value": [m.calcPassiveForceMultiplier(x) for x in q.get("passive", [])],
            "slope": [m.calcPassiveForceMultiplierDerivative(x) for x in q.get("passive", [])],
            "integral": [m.calcPassiveForceMultiplierIntegral(x) for x in q.get("passive", [])],
        },
        "velocity": {
            "value": [m.calcForceVelocityMultiplier(x) for x in q.get("velocity", [])],
            "slope": None,
        },
    }
    t = q.get("tendon")
    if t:
        m.set_tendon_strain_at_one_norm_force(t["strain"])
        out["tendon"] = {
            "value": [m.calcTendonForceMultiplier(x) for x in t["x"]],
            "slope": [m.calcTendonForceMultiplierDerivative(x) for x in t["x"]],
            "integral": [m.calcTendonForceMultiplierIntegral(x) for x in t["x"]],
        }
    return out


def equilibrium(case):
    """One muscle between ground and a body on a slider along x: the slider's coordinate is
    the muscle-tendon length. OpenSim's own initial equilibrium (equilibrateMuscles) at rest,
    at the given activation."""
    model, body, joint = slider_model()
    f, lo, ls, e0 = (case[k] for k in ("max_force", "optimal_length", "slack_length", "tendon_strain"))
    if case["curves"] == "millard2012":
        mus = osim.Millard2012EquilibriumMuscle("m", f, lo, ls, case.get("pennation", 0.0))
        mus.set_minimum_activation(0.0)
        tendon = osim.TendonForceLengthCurve()
        tendon.setStrainAtOneNormForce(e0)
        mus.setTendonForceLengthCurve(tendon)
        mus.set_fiber_damping(0.1)
    else:
        mus = osim.DeGrooteFregly2016Muscle()
        mus.setName("m")
        mus.set_max_isometric_force(f)
        mus.set_optimal_fiber_length(lo)
        mus.set_tendon_slack_length(ls)
        mus.set_tendon_strain_at_one_norm_force(e0)
        mus.set_pennation_angle_at_optimal(case.get("pennation", 0.0))
    mus.set_ignore_tendon_compliance(bool(case.get("rigid", False)))
    attach(model, body, mus)
    state = model.initSystem()
    coord = joint.updCoordinate()
    coord.setValue(state, case["mtu_length"])
    mus = osim.Muscle.safeDownCast(model.updForceSet().get("m"))
    mus.setActivation(state, case["activation"])
    model.equilibrateMuscles(state)
    model.realizeDynamics(state)
    return {
        "fiber_length": mus.getFiberLength(state),
        "tendon_force": mus.getTendonForce(state),
        "length": mus.getLength(state),
    }


def main():
    # OpenSim logs to stdout (and to opensim.log in the working directory): no log file, only
    # warnings, and the answer is the last line.
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    q = json.load(sys.stdin)
    out = {"version": osim.__version__}
    if "millard" in q:
        out["millard"] = millard_curves(q["millard"])
    if "degroote" in q:
        out["degroote"] = degroote_curves(q["degroote"])
    out["millard_shaped"] = [millard_shaped(c) for c in q.get("millard_shaped", [])]
    out["isometric_rise"] = [isometric_rise(c) for c in q.get("isometric_rise", [])]
    out["equilibrium"] = [equilibrium(c) for c in q.get("equilibrium", [])]
    out["thelen_states"] = [thelen_states(c) for c in q.get("thelen_states", [])]
    out["thelen_rise"] = [thelen_rise(c) for c in q.get("thelen_rise", [])]
    sys.stdout.write("\n" + json.dumps(out) + "\n")


if __name__ == "__main__":
    main()
