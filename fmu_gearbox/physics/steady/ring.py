"""The balance model: the 3-D model's, the elastic ring's and the flexible housing's coordinates in
the harmonic balance (docs/steady-state.md, "The elastic ring" and "On the 3-D model and the
flexible housing").

They are more coordinates of the C model's own residual: the balance evaluates the kernel with
their arrays (gm_balance.c ``gm_balance_model_*``, built by the same gm_three_d_build.h,
gm_ring_build.h and gm_housing_build.h as the time-domain model's, from the same gear-set text),
in the Simulator's order -- planar, out-of-plane (3-D), ring modes, housing modes.  The planar
rigid model has no handle (the plain arrays' fast path, gear.py).
"""

from __future__ import annotations

import ctypes

import numpy as np

from ...errors import ParameterError
from .. import clib

_FUNCS = None
N_PARTS = 13   # gm_balance.h GM_BALANCE_PARTS


def _funcs():
    global _FUNCS
    if _FUNCS is None:
        a, i, vp = ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p
        _FUNCS = {
            "new": clib.function("gm_balance_model_new", vp, ctypes.c_char_p, i, a, ctypes.c_char_p, ctypes.c_size_t),
            "free": clib.function("gm_balance_model_free", None, vp),
            "parts": clib.function("gm_balance_model_parts", i, vp, a),
            "widths": clib.function("gm_balance_model_face_widths", None, vp, a),
            "modes": clib.function("gm_balance_model_ring_modes", i, vp, a),
            "nodal": clib.function("gm_balance_model_nodal_diameters", i, vp, a, a),
            "housing": clib.function("gm_balance_model_housing_modes", i, vp, a, a),
            "samples": clib.function("gm_balance_model_samples", None, vp, i, i, a, a, a, a, a, a, i,
                                     a, a, a, a, a, a, a, a, a, i, a, a, a),
            "evaluate": clib.function("gm_balance_model_evaluate", None, vp, i, i, a, a, a, a, a, a, i,
                                      a, a, a, a, a, a),
            "dense": clib.function("gm_balance_model_dense", None, vp, i, i, a, a, a, a, a, a, i,
                                   a, a, a, a, a, a, a, i, a, a, a),
            "slices": clib.function("gm_balance_model_slices", i, vp, i, a, a, a, a, i, a, a, a, a),
        }
    return _FUNCS


def simulator_text(sim) -> str:
    """The gear-set text the Simulator built its C model from (simulator.py: the same calls,
    with the ring's out-of-plane modes' line when its options have them)."""
    from ..dynamics.cdata import gearset_text

    o = sim.options
    text = gearset_text(sim.gearset, three_d=o.three_d, elastic_ring=True, ring_damping_ratio=o.ring_damping_ratio,
                        ring_nodal_diameters=o.ring_nodal_diameters, fixed_member=o.fixed_member,
                        ring_cutoff_hz=o.ring_cutoff_hz, housing=o.housing,
                        housing_damping_ratio=o.housing_damping_ratio, housing_cutoff_hz=o.housing_cutoff_hz)
    if o.ring_out_of_plane:
        from ..dynamics.elastic_ring_oop import with_out_of_plane

        text = with_out_of_plane(text, sim.gearset, o.ring_damping_ratio, o.ring_nodal_diameters, o.ring_cutoff_hz)
    return text


class BalanceModel:
    """The C handle of one gear set's 3-D, elastic-ring and housing arrays for the balance (module
    docstring); ``mode``: the Simulator's boundary modes (KernelData.MODE)."""

    def __init__(self, text: str, n_planets: int, mode):
        f = _funcs()
        err = clib.error_buffer()
        mode = np.ascontiguousarray(mode, dtype=np.int32)
        self._h = f["new"](text.encode(), int(n_planets), mode.ctypes.data, err, len(err))
        if not self._h:
            raise ParameterError(f"steady state: {clib.message(err)}")
        self._free = f["free"]
        self.n_planets = int(n_planets)
        parts = np.zeros(N_PARTS, dtype=np.int32)
        f["parts"](self._h, parts.ctypes.data)
        (self.n_q, self.n_out_of_plane, self.n_modes, self.n_ring_out_of_plane_modes, self.n_housing_modes,
         self.n_rec, self.face_slices, self.roller_slices, self.axial_clearances, self.station_bearings,
         self.double_helical, self.axial_runout_bodies, self.bore_misaligned) = (int(p) for p in parts)
        widths = np.zeros(2)
        f["widths"](self._h, widths.ctypes.data)
        self.face_width_m = widths                   # sun mesh, ring mesh (0, 0: planar)
        amp = np.zeros(self.n_modes)
        f["modes"](self._h, amp.ctypes.data)
        # [m per unit modal coordinate]: the largest of the ring mode's W, V, B
        self.amplitude_m = amp
        supports = np.zeros(1, dtype=np.int32)
        self.max_nodal_diameter = int(f["nodal"](self._h, None, supports.ctypes.data))
        self.supports = int(supports[0])
        seat, seat3 = np.zeros((self.n_housing_modes, 9)), np.zeros((self.n_housing_modes, 9))
        f["housing"](self._h, seat.ctypes.data, seat3.ctypes.data)
        # per housing mode the seats' x, y [m], theta [rad] (carrier, ring, sun) and z [m], tilts [rad]
        self.housing_seat, self.housing_seat3 = seat, seat3
        self.samples = lambda *args: f["samples"](self._h, *args)
        self.evaluate = lambda *args: f["evaluate"](self._h, *args)
        self.dense = lambda *args: f["dense"](self._h, *args)
        # face slices: each slice's place along the face from its helix's centre [m] (sun mesh,
        # ring mesh: 2 x face_slices) and the helices per flank (a double helix: 2)
        self.helices = 2 if self.double_helical else 1
        offsets = np.zeros((2, max(self.face_slices, 1)))
        f["slices"](self._h, 0, None, None, None, None, 0, None, None, None, offsets.ctypes.data)
        self.slice_offsets_m = offsets[:, :self.face_slices]
        self._slices = f["slices"]

    def slice_terms(self, arrays, Q: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Per flank at the states Q, V (K x n_q each, the model's full coordinates and rates; arrays
        the plain P, C, PL, KT, ET): K x 4N x 4 -- the face tilt [rad], a double helix's half
        difference [m], the flank's stiffness at its mesh clock [N/m] and r_e [m/s], the static
        TE's part of the damper's rate (w = c' + r_e); flank 4 k + 2 mesh + fl (planet k; sun mesh
        0, ring 1; flank A 0, B 1) -- gm_balance_model_slices: slice i of helix h compresses by the
        flank's centre compression + sigma_h dq + tilt s_i."""
        Q = np.ascontiguousarray(Q, dtype=float)
        V = np.ascontiguousarray(V, dtype=float)
        P, _, PL, KT, _ = arrays
        ET = arrays[4]
        K = Q.shape[0]
        out = np.zeros((K, 4 * self.n_planets, 4))
        self._slices(self._h, int(KT.shape[1]), P.ctypes.data, PL.ctypes.data, KT.ctypes.data, ET.ctypes.data, K,
                     Q.ctypes.data, V.ctypes.data, out.ctypes.data, None)
        return out

    @property
    def ring(self) -> bool:
        return self.n_modes > 0

    def __del__(self):
        h, self._h = getattr(self, "_h", None), None
        if h:
            self._free(h)
