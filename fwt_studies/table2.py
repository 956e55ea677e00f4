"""The Table 2 view: the optimal gains' closed loop beside the open-loop platform mode (paper Table 2).

The paper compares each spar's open-loop combi mode (ω, ζ) with the closed-loop *drivetrain* poles of its
optimal gains: the rigid drivetrain J·Δφ̈ = (∂P/∂θ)/Ω₀·Δθ closed with the PI on the generator speed, the
bandwidth-design view of fwt_controller.gains.closed_loop_drivetrain (aerodynamic speed damping
neglected), with the gains scheduled at the operating pitch.  ∂P/∂θ/(J Ω₀) is the linearized model's
∂φ̈/∂θ, so J cancels.
"""
from __future__ import annotations

import os
import sys


def drivetrain(lin, kp: float, Ti: float, theta_k: float, schedule: str = 'paper') -> dict:
    """{'omega' [rad/s], 'zeta' [-], 'schedule_factor' [-]} of the rigid-drivetrain closed loop of the
    zero-pitch gains (kp, Ti) at the operating point of ``lin`` (fwt_studies.linear.LinearModel)."""
    from fwt_controller.gains import closed_loop_drivetrain
    from .linear import schedule_factor
    g = schedule_factor(lin.op.blade_pitch, theta_k, schedule)
    b = float(lin.B[lin.rotor_speed_index, 1])   # ∂φ̈/∂θ = (∂P/∂θ)/(J Ω₀), 1/s² per rad
    om = lin.op.rotor_speed
    w, z = closed_loop_drivetrain(g * kp, g * kp / Ti, b * om, 1.0, om, lin.gearbox_ratio)
    return {'omega': w, 'zeta': z, 'schedule_factor': g}


def stability_gains(args) -> tuple[dict, str]:
    """The gains of ``fwt stability``'s Table 2 view, {platform: (kp, Ti)} and where they come from:
    --kp/--ti if given (for every platform); else --gains (a results file of fwt optimize, or
    'reference'; a file that does not fit is an error); else the default results file.  The boundary
    and the pole maps need no gains, so a default file that is missing or made from other inputs is not
    an error here: a note on stderr says why it is not used (and names `fwt optimize`), and the view
    takes the controller file's gains."""
    from fwt_config.schema import ConfigError
    from .gains_file import default_path, for_consumer, reference
    if getattr(args, 'kp', None) is not None or getattr(args, 'ti', None) is not None:
        if getattr(args, 'gains', None) is not None:
            raise ConfigError('give either --kp/--ti (the same gains on every platform) or --gains, not both')
        ref = reference('nrel5mw_oc3')
        kp = args.kp if args.kp is not None else ref[0]
        ti = args.ti if args.ti is not None else ref[1]
        return {p: (kp, ti) for p in args.platforms}, f'k_p = {kp:g} s, T_i = {ti:g} s (given)'
    spec = getattr(args, 'gains', None)
    kw = dict(spars=args.platforms, added_mass=args.added_mass, interpolation=args.interpolation,
              model=getattr(args, 'model', None) or '4dof', what='fwt stability')
    if spec is not None:
        return for_consumer(spec, **kw)[:2]
    path = default_path()
    why = f'no optimal-gains results file {path} (`fwt optimize` makes it)'
    if os.path.exists(path):
        try:
            return for_consumer(path, **kw)[:2]
        except ConfigError as exc:
            why = f'not used: {exc}'
    print(f'fwt stability: note: {why}; the Table 2 view uses the controller file\'s gains (--gains reference)',
          file=sys.stderr)
    return for_consumer('reference', **kw)[:2]
