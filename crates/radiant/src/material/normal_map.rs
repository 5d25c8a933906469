//! Tangent-space normal maps: a texture that tilts the shading normal per
//! point (glTF 2.0 `normalTexture`, spec section 3.9.3).
//!
//! A texel's linear colour `c` in [0, 1]³ encodes the normal
//! `n_t = normalize((2 c_r - 1) k, (2 c_g - 1) k, 2 c_b - 1)` with `k` the
//! material's `scale`, in the tangent frame `(T, B, N)`: `T` along `dp/du`,
//! `N` the interpolated shading normal, and `B = ±(N x T)`. The texture's
//! +y is up in the image ("+X is right and +Y is up", the spec), and image
//! up is decreasing `v` (glTF's `v = 0` is the top row), so `B` is the
//! direction of `-dp/dv` projected on `N x T`: the sign is the tangent
//! basis' handedness, which the spec stores in `TANGENT.w` and which is
//! derived here from the triangle's texture coordinates (mirrored uv
//! layouts flip it). The tangents are per triangle, from its uv
//! derivatives; the spec's `TANGENT` attribute and MikkTSpace's smoothing
//! across triangles are not used.
//!
//! The map changes the shading frame only: the geometric normal, which
//! decides sides and ray offsets, stays the triangle's.

use super::{Frame, Texture};
use crate::geom::Vec3;

/// A normal texture and its `scale` (glTF's `normalTexture.scale`, 1 by
/// default), which multiplies the tangent-plane components.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMap {
    pub texture: Texture,
    pub scale: f64,
}

impl NormalMap {
    /// The tangent-space normal the texel at `uv` encodes (unit; the
    /// unperturbed `(0, 0, 1)` where the texel decodes to zero length).
    pub fn tangent_normal(&self, uv: [f64; 2]) -> Vec3 {
        let c = self.texture.eval(uv);
        let n = Vec3::new((2.0 * c.r - 1.0) * self.scale, (2.0 * c.g - 1.0) * self.scale, 2.0 * c.b - 1.0);
        n.try_normalize().unwrap_or(Vec3::Z)
    }

    /// The shading frame tilted by the map at `uv`. `frame` is the
    /// unperturbed one (`s` along `dp/du`, `n` the shading normal, `t = n x
    /// s`) and `handedness` is +1 where `n x s` points to decreasing `v`
    /// (image up), -1 where it points to increasing `v`. The new frame
    /// keeps `s` as close to `dp/du` as the tilted normal allows.
    pub fn perturb(&self, frame: &Frame, handedness: f64, uv: [f64; 2]) -> Frame {
        let nt = self.tangent_normal(uv);
        let n = (nt.x * frame.s + handedness * nt.y * frame.t + nt.z * frame.n).try_normalize();
        let Some(n) = n else { return *frame };
        let Some(s) = (frame.s - n * n.dot(frame.s)).try_normalize() else { return Frame::from_z(n) };
        Frame { s, t: n.cross(s), n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Rgb;
    use crate::material::UvTransform;

    fn flat(colour: Rgb, scale: f64) -> NormalMap {
        let texture = Texture::Checkerboard { color0: colour, color1: colour, to_uv: UvTransform::default() };
        NormalMap { texture, scale }
    }

    fn assert_orthonormal(f: &Frame) {
        for (a, b) in [(f.s, f.t), (f.t, f.n), (f.n, f.s)] {
            assert!(a.dot(b).abs() < 1e-12, "{f:?}");
        }
        for v in [f.s, f.t, f.n] {
            assert!((v.length() - 1.0).abs() < 1e-12, "{f:?}");
        }
        assert!(f.s.cross(f.t).distance(f.n) < 1e-12, "right-handed: {f:?}");
    }

    /// The flat texel (0.5, 0.5, 1) leaves the frame as it is.
    #[test]
    fn the_neutral_texel_keeps_the_frame() {
        let frame = Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };
        let f = flat(Rgb::new(0.5, 0.5, 1.0), 1.0).perturb(&frame, 1.0, [0.3, 0.7]);
        assert!(f.n.distance(Vec3::Z) < 1e-12 && f.s.distance(Vec3::X) < 1e-12);
    }

    /// A texel encoding (sin a, 0, cos a) tilts the normal by `a` towards
    /// `T`; green tilts it towards `B`, whose side the handedness picks;
    /// `scale` multiplies the tangent-plane part (tan a' = k tan a).
    #[test]
    fn texels_tilt_the_normal_towards_tangent_and_bitangent() {
        let frame = Frame { s: Vec3::X, t: Vec3::Y, n: Vec3::Z };
        let a = 0.3f64;
        let encode = |x: f64| 0.5 * (x + 1.0);
        let red = flat(Rgb::new(encode(a.sin()), 0.5, encode(a.cos())), 1.0);
        let n = red.perturb(&frame, 1.0, [0.0; 2]).n;
        assert!(n.distance(Vec3::new(a.sin(), 0.0, a.cos())) < 1e-12, "{n}");
        let green = flat(Rgb::new(0.5, encode(a.sin()), encode(a.cos())), 1.0);
        for h in [1.0, -1.0] {
            let f = green.perturb(&frame, h, [0.0; 2]);
            assert!(f.n.distance(Vec3::new(0.0, h * a.sin(), a.cos())) < 1e-12, "{h}: {}", f.n);
            assert_orthonormal(&f);
        }
        let doubled = NormalMap { scale: 2.0, ..red }.perturb(&frame, 1.0, [0.0; 2]).n;
        assert!((doubled.x / doubled.z - 2.0 * a.tan()).abs() < 1e-12, "{doubled}");
    }

    /// A black texel decodes to (-1, -1, -1): a normal behind the surface
    /// is still a unit vector and the frame stays orthonormal.
    #[test]
    fn any_texel_gives_an_orthonormal_frame() {
        let frame = Frame::from_z(Vec3::new(0.2, -0.5, 0.8).normalize());
        for c in [Rgb::BLACK, Rgb::WHITE, Rgb::new(0.5, 0.5, 0.5), Rgb::new(1.0, 0.0, 0.5)] {
            assert_orthonormal(&flat(c, 1.0).perturb(&frame, -1.0, [0.5; 2]));
        }
    }
}
