"""weft's cloth as a Mitsuba 3 BSDF: `weft.mitsuba.register()` registers the plugin
`microcylinder` with the properties of weft's own scene files (docs/scene-format.md):
`preset` or `fabric`, every fabric-file override (`warp.gamma_s`, `weft.albedo`,
`warp.offsets` as a string, `tangent_samples`, ...), `back` and the `back.` overrides,
`rotation`, and `warp.albedo` / `weft.albedo` as Mitsuba textures. In `mi.load_dict`,
which reserves '.', write `warp_gamma_s` for `warp.gamma_s` (`back_warp_eta` for
`back.warp.eta`). The properties are built
by weft's scene loader itself, so they mean what they mean to `weft render`.

Evaluation, pdf and sampling are weft's (`weft.Cloth`), so MIS in Mitsuba's `path`
integrator works. In a JIT variant (`llvm_ad_rgb`, `cuda_ad_rgb`) every call receives a
whole wavefront and hands it to weft's parallel kernels as numpy arrays: `register()`
turns off Dr.Jit's symbolic loops and calls (`dr.JitFlag.SymbolicLoops`,
`dr.JitFlag.SymbolicCalls`) so that loops and calls are evaluated and the arrays have
values; it never calls Python once per lane. In `scalar_rgb` each call is one lane.
"""

import os
from xml.sax.saxutils import quoteattr

import numpy as np

from . import Cloth, _weft

ALBEDO_KEYS = ("warp.albedo", "weft.albedo")


def register():
    """Register `microcylinder` with the current Mitsuba variant (call after
    `mitsuba.set_variant`). In a JIT variant this also sets
    `dr.JitFlag.SymbolicLoops` and `dr.JitFlag.SymbolicCalls` to False."""
    import drjit as dr
    import mitsuba as mi

    if mi.variant() is None:
        raise RuntimeError("call mitsuba.set_variant(...) before weft.mitsuba.register()")
    if not mi.variant().startswith("scalar"):
        dr.set_flag(dr.JitFlag.SymbolicLoops, False)
        dr.set_flag(dr.JitFlag.SymbolicCalls, False)
    mi.register_bsdf("microcylinder", lambda props: _plugin_class(mi)(props))


_CLASSES = {}


def _plugin_class(mi):
    """The plugin class for the current variant (Mitsuba's types differ per variant)."""
    variant = mi.variant()
    if variant not in _CLASSES:
        _CLASSES[variant] = _make_class(mi)
    return _CLASSES[variant]


def weft_name(name):
    """The scene-file name of a property: `mi.load_dict` reserves '.', so there
    `warp_gamma_s` stands for `warp.gamma_s` and `back_weft_kd` for `back.weft.kd`."""
    out = name
    if out.startswith("back_") and out != "back_":
        out = "back." + out[5:]
    head, _, rest = out.rpartition(".")
    for side in ("warp_", "weft_"):
        if rest.startswith(side):
            rest = rest[:4] + "." + rest[5:]
    return f"{head}.{rest}" if head else rest


def _xml_properties(mi, props):
    """The properties weft's loader takes, as XML elements, and the textured albedos."""
    elements, textures = [], {}
    for key in props.keys():
        kind, value, name = props.type(key), props[key], weft_name(key)
        T = mi.Properties.Type
        if name in ALBEDO_KEYS and kind == T.Object and isinstance(value, mi.Texture):
            textures[name] = value
        elif kind == T.String:
            if name == "fabric" or (name == "back" and value.endswith(".toml")):
                resolver = mi.file_resolver() if hasattr(mi, "file_resolver") else mi.Thread.thread().file_resolver()
                value = str(resolver.resolve(value))
            elements.append(f"<string name={quoteattr(name)} value={quoteattr(value)}/>")
        elif kind == T.Float:
            elements.append(f"<float name={quoteattr(name)} value=\"{float(value)!r}\"/>")
        elif kind == T.Integer:
            elements.append(f"<integer name={quoteattr(name)} value=\"{int(value)}\"/>")
        elif kind == T.Bool:
            elements.append(f"<boolean name={quoteattr(name)} value=\"{str(bool(value)).lower()}\"/>")
        elif kind == T.Color:
            rgb = ", ".join(repr(float(c)) for c in value)
            elements.append(f"<rgb name={quoteattr(name)} value=\"{rgb}\"/>")
        elif kind == T.Object and isinstance(value, mi.Texture):
            raise ValueError(f"microcylinder: '{name}' cannot be a texture; only "
                             f"warp.albedo and weft.albedo can")
        else:
            raise ValueError(f"microcylinder: property '{name}' of type {kind} is not one "
                             f"of the microcylinder bsdf's (docs/scene-format.md)")
    return "".join(elements), textures


def _make_class(mi):
    import drjit as dr

    scalar = mi.variant().startswith("scalar")

    def to_numpy(v, width):
        """A Mitsuba value (one lane or a wavefront) as an (N, width) float64 array."""
        a = np.asarray(v, dtype=np.float64)
        if width == 1:
            return a.reshape(-1, 1)
        return (a.reshape(width, 1) if a.ndim == 1 else a).T

    def column(a):
        a = np.ascontiguousarray(a, dtype=np.float32)
        return float(a[0]) if scalar else mi.Float(a)

    def vector(a):
        return mi.Vector3f(column(a[:, 0]), column(a[:, 1]), column(a[:, 2]))

    def colour(a):
        return mi.Color3f(column(a[:, 0]), column(a[:, 1]), column(a[:, 2]))

    def directions(v, active):
        """Local directions, with inactive and degenerate lanes set to the normal (their
        results are masked to zero); returns the array and the lanes that count."""
        d = to_numpy(v, 3)
        ok = np.isfinite(d).all(axis=1) & (np.abs(d).sum(axis=1) > 0)
        ok &= to_numpy(active, 1)[:, 0].astype(bool) if not scalar else bool(active)
        d[~ok] = (0.0, 0.0, 1.0)
        return d, ok

    flags = (mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide | mi.BSDFFlags.BackSide)

    class Microcylinder(mi.BSDF):
        """weft's microcylinder cloth (see weft.mitsuba)."""

        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            xml, textures = _xml_properties(mi, props)
            self.cloth = Cloth.__new__(Cloth)
            self.cloth._core = _weft.cloth_from_properties(xml, os.getcwd())
            front = self.cloth._core.front.params()
            self.textures = [textures.get(k) for k in ALBEDO_KEYS]
            self.fixed = [np.array(front[s]["albedo"]) for s in ("warp", "weft")]
            self.m_components = [flags]
            self.m_flags = flags

        def _albedo(self, si, active, n):
            """Per-lane albedos (N, 6) when a texture gives one, else None."""
            if not any(t is not None for t in self.textures):
                return None
            sets = []
            for tex, fixed in zip(self.textures, self.fixed):
                if tex is None:
                    sets.append(np.tile(fixed, (n, 1)))
                else:
                    sets.append(np.clip(to_numpy(tex.eval(si, active), 3), 0.0, None))
            return np.nan_to_num(np.hstack(sets))

        def _enabled(self, ctx):
            return ctx.is_enabled(mi.BSDFFlags.GlossyReflection, 0)

        def _eval(self, si, wo, active):
            v, ok_v = directions(si.wi, active)
            l, ok_l = directions(wo, active)
            albedo = self._albedo(si, active, len(v))
            f = self.cloth.eval(l, v, albedo=albedo)
            f[~(ok_v & ok_l)] = 0.0
            return f, v, l, ok_v & ok_l

        def eval(self, ctx, si, wo, active=True):
            if not self._enabled(ctx):
                return mi.Color3f(0.0)
            f, _, _, _ = self._eval(si, wo, active)
            return colour(f)

        def pdf(self, ctx, si, wo, active=True):
            if not self._enabled(ctx):
                return mi.Float(0.0)
            v, ok_v = directions(si.wi, active)
            l, ok_l = directions(wo, active)
            p = self.cloth.pdf(v, l)
            p[~(ok_v & ok_l)] = 0.0
            return column(p)

        def eval_pdf(self, ctx, si, wo, active=True):
            if not self._enabled(ctx):
                return mi.Color3f(0.0), mi.Float(0.0)
            f, v, l, ok = self._eval(si, wo, active)
            p = self.cloth.pdf(v, l)
            p[~ok] = 0.0
            return colour(f), column(p)

        def sample(self, ctx, si, sample1, sample2, active=True):
            bs = mi.BSDFSample3f()
            v, ok = directions(si.wi, active)
            n = len(v)
            u = np.hstack([to_numpy(sample1, 1), to_numpy(sample2, 2)])
            u = np.clip(np.nan_to_num(u), 0.0, np.nextafter(1.0, 0.0))
            wi, weight, pdf = self.cloth.sample(v, u)
            ok &= pdf > 0
            if self._enabled(ctx) is False:
                ok[:] = False
            albedo = self._albedo(si, active, n)
            if albedo is not None and ok.any():
                f = self.cloth.eval(np.where(ok[:, None], wi, (0.0, 0.0, 1.0)), v, albedo=albedo)
                weight = np.where(ok[:, None], f / np.where(ok, pdf, 1.0)[:, None], 0.0)
            wi[~ok] = (0.0, 0.0, 1.0)
            weight[~ok] = 0.0
            pdf[~ok] = 0.0
            bs.wo = vector(wi)
            bs.pdf = column(pdf)
            bs.eta = 1.0
            bs.sampled_type = mi.UInt32(+mi.BSDFFlags.GlossyReflection)
            bs.sampled_component = mi.UInt32(0)
            return bs, colour(weight)

        def to_string(self):
            return "Microcylinder[weft]"

    return Microcylinder
