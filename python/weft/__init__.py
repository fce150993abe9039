"""weft from Python: the microcylinder cloth BSDF of Sadeghi et al. (2013) on numpy
arrays, weft's renderer, and (in `weft.mitsuba`) a Mitsuba 3 plugin.

Directions are rows of an (N, 3) array (or one (3,) vector) in the local frame
(u, v, n) = (warp, weft, normal); `wi` points to the light, `wo` to the viewer. Rows are
normalised on the way in, as `weft bsdf eval` normalises its CSV. Results are float32,
the precision weft computes in; every kernel runs in parallel with the GIL released.

    import numpy as np, weft
    satin = weft.Fabric.preset("polyester-satin-charmeuse")
    wi = np.array([[0.5, 0.0, 0.866]]); wo = np.array([[-0.5, 0.1, 0.86]])
    F = satin.eval(wi, wo)               # (1, 3): the projected BSDF, cosine included
    image, stats = weft.render("scenes/satin-cushion.xml", spp=16)
"""

import numpy as np

from . import _arrays
from . import _weft

__all__ = ["Fabric", "Cloth", "presets", "render"]


def presets():
    """The preset keys with their one-line descriptions, as `weft bsdf presets` lists them."""
    return dict(_weft.presets())


def _lobe_and_direction(u, single):
    """(N, 3) numbers as they are; (N, 2) with the lobe's number taken from the low digits
    of the first (frac(4096 u0)), so that two numbers drive the whole draw."""
    if u.shape[1] == 3:
        return u
    lobe = np.mod(u[:, 0] * 4096.0, 1.0)
    return np.ascontiguousarray(np.column_stack([lobe, u[:, 0], u[:, 1]]))


class _Kernels:
    """The vectorised calls shared by Fabric and Cloth; `_core` is the Rust object."""

    def eval(self, wi, wo):
        """The projected BSDF F(wi, wo) (cosine included), (N, 3) linear RGB."""
        wi, single_i = _arrays.directions("wi", wi)
        wo, single_o = _arrays.directions("wo", wo)
        _arrays.same_rows(wi=wi, wo=wo)
        return _arrays.from_bytes(self._core.eval(wi.tobytes(), wo.tobytes()), 3, single_i and single_o)

    def pdf(self, wo, wi):
        """The density (1/sr) with which `sample` returns wi for wo, (N,)."""
        wo, single_o = _arrays.directions("wo", wo)
        wi, single_i = _arrays.directions("wi", wi)
        _arrays.same_rows(wo=wo, wi=wi)
        return _arrays.from_bytes(self._core.pdf(wo.tobytes(), wi.tobytes()), 1, single_i and single_o)

    def sample(self, wo, u):
        """Draws wi for each row of wo from the numbers u in [0, 1).

        u of shape (N, 3): the lobe's number, then the direction's two (what weft's
        renderer and `weft bsdf sample` pass); of shape (N, 2): the direction's two, the
        lobe's number taken from the low digits of the first. Returns (wi (N, 3),
        weight (N, 3) = F / pdf, pdf (N,)); a failed draw (below the horizon) has all
        zeros.
        """
        wo, single_o = _arrays.directions("wo", wo)
        u, single_u = _arrays.rows("u", u, (2, 3))
        _arrays.same_rows(wo=wo, u=u)
        u = _lobe_and_direction(u, single_u)
        out = _arrays.from_bytes(self._core.sample(wo.tobytes(), u.tobytes()), 7, False)
        wi, weight, pdf = out[:, 0:3].copy(), out[:, 3:6].copy(), out[:, 6].copy()
        if single_o and single_u:
            return wi[0], weight[0], pdf[0]
        return wi, weight, pdf


class Fabric(_Kernels):
    """One woven fabric in its local frame (u, v, n). Build it with `Fabric.preset`,
    `Fabric.from_file` or `Fabric.from_toml`; invalid parameters raise ValueError naming
    the parameter (and the file and line for a file)."""

    def __init__(self, core):
        if not isinstance(core, _weft.Fabric):
            raise TypeError("use Fabric.preset, Fabric.from_file or Fabric.from_toml")
        self._core = core

    @staticmethod
    def preset(key):
        """The preset `key` (see `weft.presets()`)."""
        return Fabric(_weft.Fabric.preset(str(key)))

    @staticmethod
    def from_file(path):
        """A fabric file (TOML, docs/fabric-format.md)."""
        return Fabric(_weft.Fabric.from_file(str(path)))

    @staticmethod
    def from_toml(text, name="<string>"):
        """A fabric file's text; `name` names it in error messages."""
        return Fabric(_weft.Fabric.from_toml(str(text), str(name)))

    @property
    def params(self):
        """The parameters as a dict, keyed as in fabric files (angles in degrees)."""
        return self._core.params()

    def to_toml(self):
        """The fabric as a fabric file, every parameter written out."""
        return self._core.to_toml()

    def eval_conventional(self, wi, wo):
        """The conventional BSDF f = F / cos(theta_i), 0 where wi is below the surface."""
        wi, single_i = _arrays.directions("wi", wi)
        wo, single_o = _arrays.directions("wo", wo)
        _arrays.same_rows(wi=wi, wo=wo)
        data = self._core.eval_conventional(wi.tobytes(), wo.tobytes())
        return _arrays.from_bytes(data, 3, single_i and single_o)

    def albedo(self, wo, resolution=(256, 512), return_error=False):
        """The directional albedo rho(wo) = integral of F(wi, wo) dwi, (N, 3), by the
        midpoint rule on `resolution` = (cells in cos theta_i, cells in phi_i), as
        `weft bsdf albedo`; with `return_error`, also |rho - rho at half resolution|."""
        wo, single = _arrays.directions("wo", wo)
        try:
            n_cos, n_phi = (int(r) for r in resolution)
        except (TypeError, ValueError):
            raise ValueError(f"resolution: expected two integers, got {resolution!r}") from None
        out = _arrays.from_bytes(self._core.albedo(wo.tobytes(), n_cos, n_phi), 6, False)
        value, error = out[:, 0:3].copy(), out[:, 3:6].copy()
        if single:
            value, error = value[0], error[0]
        return (value, error) if return_error else value

    def __repr__(self):
        return f"<weft.Fabric warp eta={self.params['warp']['eta']} weft eta={self.params['weft']['eta']}>"


class Cloth(_Kernels):
    """A two-sided cloth in the shading frame: `front` seen from the side the normal
    points to, `back` (default: the front) from the other, the thread frame turned
    `rotation` degrees about the normal. What weft's renderer and the Mitsuba plugin use.
    `eval` takes an optional `albedo` (N, 6): the warp's and the weft's RGB per row,
    replacing the facing fabric's (textured albedos)."""

    def __init__(self, front, back=None, rotation=0.0):
        if not isinstance(front, Fabric) or not (back is None or isinstance(back, Fabric)):
            raise TypeError("Cloth(front, back=None, rotation=0.0) takes weft.Fabric objects")
        self._core = _weft.Cloth(front._core, None if back is None else back._core, float(rotation))

    def eval(self, wi, wo, albedo=None):
        if albedo is None:
            return super().eval(wi, wo)
        wi, single_i = _arrays.directions("wi", wi)
        wo, single_o = _arrays.directions("wo", wo)
        albedo, _ = _arrays.rows("albedo", albedo, (6,))
        _arrays.same_rows(wi=wi, wo=wo, albedo=albedo)
        data = self._core.eval(wi.tobytes(), wo.tobytes(), albedo.tobytes())
        return _arrays.from_bytes(data, 3, single_i and single_o)

    eval.__doc__ = _Kernels.eval.__doc__


def render(scene_path, spp=None, resolution=None, seed=None, threads=None, defines=None):
    """Renders a scene file as `weft render` does with the same flags.

    `resolution` is (width, height); `defines` a dict of `$name` parameters (the CLI's
    `-D name=value`). Returns (image, stats): the image a float32 array (H, W, 3) of
    linear radiance, top row first, and the statistics (time in seconds, samples, rays,
    dropped samples, spp, seed, resolution, mean, mean_standard_error, warnings).
    Ctrl-C (KeyboardInterrupt) stops the render within a few milliseconds.
    """
    if resolution is not None:
        try:
            w, h = (int(r) for r in resolution)
        except (TypeError, ValueError):
            raise ValueError(f"resolution: expected (width, height), got {resolution!r}") from None
        resolution = (w, h)
    for name, value in (("spp", spp), ("seed", seed), ("threads", threads)):
        if value is not None and (not isinstance(value, (int, np.integer)) or value < 0):
            raise ValueError(f"{name}: expected a non-negative integer, got {value!r}")
    if defines is not None:
        if not isinstance(defines, dict):
            raise ValueError(f"defines: expected a dict of name -> value, got {type(defines).__name__}")
        defines = [(str(k), str(v)) for k, v in defines.items()]
    data, width, height, stats = _weft.render(
        str(scene_path),
        None if spp is None else int(spp),
        resolution,
        None if seed is None else int(seed),
        None if threads is None else int(threads),
        defines,
    )
    image = np.frombuffer(data, dtype=np.float32).reshape(height, width, 3).copy()
    return image, stats
