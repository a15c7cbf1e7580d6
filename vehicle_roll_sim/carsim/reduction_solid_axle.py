"""Solid axles from their own geometry (extended import): springs and dampers at their seats.

The default import gives a solid axle's springs and dampers as wheel rates equivalent in
roll (``x (L_SPRINGS / L_TRACK)^2``), which makes the axle's heave and pitch rates too soft
by that factor (0.46 on the pickup). The extended vehicle puts them where they are:

* ``spring_track_<axle>`` = ``L_SPRINGS(a)``, ``damper_track_<axle>`` = ``L_DAMPERS(a)``: the
  model's rigid axle carries its springs at +-L_SPRINGS/2 and dampers at +-L_DAMPERS/2.
* ``spring_stiffness_xx`` and ``damping_xx`` become the seat rates: the wheel rates over
  ``(L / L_TRACK)^2`` (the spring's own rate x CMP_SPR_SEAT^2, the damper's x CMP_DAMP^2).
* The spring and damper tables go to the seat the same way: a wheel-curve point (q, F)
  becomes (q L / L_TRACK, F L_TRACK / L), so each seat force is the table's at the seat's own
  travel. The stops stay at the wheels (their travel is given per unit wheel jounce).
"""

from __future__ import annotations

import dataclasses

from vehicle_roll_sim.carsim.reduction_quantities import AXLES, Reduction
from vehicle_roll_sim.carsim.units import LENGTH
from vehicle_roll_sim.physics.suspension_table import Curve, SuspensionTables

_SEATS = (("spring", "L_SPRINGS", "spring_stiffness"), ("damper", "L_DAMPERS", "damping"))


def _to_seat(curve: Curve | None, ratio: float) -> Curve | None:
    """A wheel curve at a seat whose travel is ``ratio`` (seat spacing / track) of the
    wheel's: x times ratio, force over ratio."""
    if curve is None:
        return None
    return Curve(tuple(v * ratio for v in curve.x), tuple(v / ratio for v in curve.y))


def solid_axle_seats(r: Reduction, tables: SuspensionTables | None) -> SuspensionTables | None:
    """Seat spacings and seat rates for the solid axles that give ``L_SPRINGS`` /
    ``L_DAMPERS``; returns the suspension tables with their spring and damper curves moved
    to the seats (or ``tables`` unchanged)."""
    params = r.params
    slots: dict[str, list[Curve | None]] = {
        "spring": list(tables.spring) if tables is not None else [None] * 4,
        "damper": list(tables.damper) if tables is not None else [None] * 4,
    }
    for axle_name, axle in AXLES:
        if params.get(f"solid_axle_{axle_name}", 0.0) < 0.5 or axle not in r.tracks:
            continue
        track = r.tracks[axle]
        for slot, keyword, scalar in _SEATS:
            entry = r.par.get(keyword, axle)
            if entry is None or entry.value is None:
                continue
            spacing = r.reducer.scalar(keyword, (axle,), LENGTH)
            if not 0.0 < spacing.value <= track:
                continue  # seats outside the wheels: keep the wheel rates
            ratio = spacing.value / track
            name = f"{slot}_track_{axle_name}"
            r.put(name, spacing.value, spacing.inputs,
                  f"{keyword}({axle}): the solid axle's {slot}s act there", "m")
            for side in ("l", "r"):
                corner = f"{axle_name[0]}{side}"
                key = f"{scalar}_{corner}"
                if key in params:
                    before = r.provenance[key]
                    r.put(key, params[key] / ratio**2, before["inputs"],
                          f"{before['rule']}; at the seat: / ({keyword}/L_TRACK)^2 = "
                          f"/ {ratio**2:.4g}", before.get("si_unit", ""))
                i = ("fl", "fr", "rl", "rr").index(corner)
                slots[slot][i] = _to_seat(slots[slot][i], ratio)
    if tables is None:
        return None
    return dataclasses.replace(tables, spring=tuple(slots["spring"]),
                               damper=tuple(slots["damper"]))
