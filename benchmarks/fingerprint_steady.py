"""SHA-256 fingerprints of three harmonic-balance curves of seed 000's PG-B (every coefficient,
statistic and Floquet multiplier), to show that a change leaves the k = 1 results bit-identical (the
subharmonic option, docs/steady-state.md "Subharmonic orbits"): run it on the tree before and after
and compare the two outputs.

    python benchmarks/fingerprint_steady.py TREE > fingerprints.json

TREE: a checkout with its library built in place (its package is put first on sys.path).  Curves:
a 12-speed sweep 280-310 rpm across the contact loss (H = 8), an arclength curve 250-320 rpm of 15
points (H = 8), a 3-speed sweep with gravity (common period 68 mesh periods, H = 3, one sideband);
10 um profile error, 45 % stiffness wave, 133.3 um backlash.  ~5 s.
"""

import hashlib
import json
import sys

tree = sys.argv[1]
sys.path.insert(0, tree)

import numpy as np  # noqa: E402

import fmu_gearbox as fg  # noqa: E402

OV = {"carrier.bearing_to": "housing", "mesh.sun_planet.model": "fourier", "mesh.ring_planet.model": "fourier",
      "mesh.sun_planet.fourier_cos": [0.45], "mesh.ring_planet.fourier_cos": [0.45],
      "mesh.sun_planet.profile_error_um": [10], "mesh.ring_planet.profile_error_um": [10],
      "mesh.sun_planet.backlash_um": 133.3, "mesh.ring_planet.backlash_um": 133.3}


def digest(fr) -> dict:
    out = {}
    for name in ("speed_rpm", "alternating_rms_N", "peak_N", "mean_N", "max_multiplier"):
        out[name] = hashlib.sha256(np.ascontiguousarray(getattr(fr, name)).tobytes()).hexdigest()
    out["multipliers"] = hashlib.sha256(np.array([np.sort_complex(p.stability.multipliers) for p in fr.points])
                                        .tobytes()).hexdigest()
    out["coefficients"] = hashlib.sha256(np.array([p.coefficients for p in fr.points]).tobytes()).hexdigest()
    return out


def main():
    o = fg.SteadyOptions(harmonics=8)
    common = dict(input_member="carrier", overrides=OV)
    runs = {"sweep_contact_loss": fg.frequency_response("guo2014-pg-b", list(np.linspace(280, 310, 12)), 5000.0,
                                                        options=o, method="sweep", **common),
            "arclength": fg.frequency_response("guo2014-pg-b", (250, 320), 5000.0, options=o, points=15, **common),
            "gravity": fg.frequency_response("guo2014-pg-b", list(np.linspace(100, 110, 3)), 5000.0,
                                             options=fg.SteadyOptions(harmonics=3, sidebands=1), method="sweep",
                                             gravity="horizontal", **common)}
    print(json.dumps({name: digest(fr) for name, fr in runs.items()}, indent=1))


if __name__ == "__main__":
    main()
