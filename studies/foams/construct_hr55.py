#!/usr/bin/env python3
"""Print studies/foams/hr55.toml: a CONSTRUCTED high-resilience foam beside PU 40.

seatopt ships one representative foam (pu40.toml, model.md section 4). A study that compares two
foams needs a second; no measured high-resilience foam is at hand, so this one is built from PU 40
by stated factors, in the directions high-resilience (HR) foams differ from conventional
polyurethane (higher density, a stiffer and more progressive static curve, less hysteresis):

- reference density 55 kg/m^3 (the density exponent of PU 40, 2.0);
- static curve: PU 40's stress times 1.30 up to strain 0.40, rising linearly to 1.60 at 0.80
  (a higher support factor);
- dynamic rows at PU 40's (pre-strain, amplitude) points: k and C1 times 1.30, C2 times 0.70
  (less loss), alpha 0.35 in place of 0.40, b unchanged (C2 >= b C1 still holds with margin).

It is not a measurement: replace it with a fitted foam (`seatopt fit-foam`) before trusting a
comparison. Run: python3 studies/foams/construct_hr55.py > studies/foams/hr55.toml
"""
import pathlib
import re
import tomllib

HERE = pathlib.Path(__file__).parent
pu40 = tomllib.loads((HERE / "pu40.toml").read_text())["foam"]


def static_factor(strain):
    if strain <= 0.40:
        return 1.30
    return 1.30 + (1.60 - 1.30) * (strain - 0.40) / (0.80 - 0.40)


# Each PU 40 row's provenance comment, in file order.
origins = re.findall(r"^\[\[foam\.dynamic\]\]\s*#\s*(.*)$", (HERE / "pu40.toml").read_text(), re.M)

curve = pu40["static_curve"]
stress = [round(s * static_factor(e), 1) for e, s in zip(curve["strain"], curve["stress_pa"])]
out = [
    "# HR 55: a CONSTRUCTED high-resilience foam, 55 kg/m^3, for studies that choose between foams.",
    "#",
    "# PARAMETERS ARE CONSTRUCTED, NOT MEASURED: printed by studies/foams/construct_hr55.py from",
    "# pu40.toml (itself constructed, model.md section 4) by stated factors: static stress x1.30 up to",
    "# strain 0.40 rising to x1.60 at 0.80; k and C1 x1.30, C2 x0.70, alpha 0.35 (PU 40: 0.40), b as PU 40.",
    "# The directions are those of high-resilience foam (denser, more progressive, less loss); the",
    "# magnitudes are assumptions. Replace it with a fitted foam (`seatopt fit-foam`).",
    "#",
    "# Use it as a design choice:  [design] foam = [\"foams/pu40.toml\", \"foams/hr55.toml\"]",
    "# or for one case:            [[case]] foam = { from = \"foams/hr55.toml\" }",
    "",
    "[foam]",
    'name = "HR 55 (constructed)"',
    "density_kg_per_m3 = 55.0",
    f"density_exponent = {pu40['density_exponent']:.1f}",
    "static_curve = { strain = [%s], stress_pa = [%s] }"
    % (", ".join(f"{e:.2f}" for e in curve["strain"]), ", ".join(f"{s:.1f}" for s in stress)),
    "",
    "# Fractional Zener constants over (pre-strain, amplitude), at PU 40's points; alpha 0.35, b 0.020 s^alpha.",
]
for row, origin in zip(pu40["dynamic"], origins):
    out += [
        f"[[foam.dynamic]]  # from PU 40's row ({origin})",
        f"pre_strain = {row['pre_strain']}",
        f"strain_amplitude = {row['strain_amplitude']}",
        f"k_pa = {row['k_pa'] * 1.30:.1f}",
        "alpha = 0.35",
        f"b_s_alpha = {row['b_s_alpha']}",
        f"c1_pa = {row['c1_pa'] * 1.30:.1f}",
        f"c2_pa_s_alpha = {row['c2_pa_s_alpha'] * 0.70:.1f}",
        "",
    ]
print("\n".join(out).rstrip())
