//! Linear-algebra aliases and the rigid-body kinematics conventions of AQWA.
//!
//! Everything inside the plugin is `f64` ([`Real`]); the ABI converts from and to AQWA's `f32`
//! exactly once per call. Frames: FRA is AQWA's fixed reference axes (origin on the mean free
//! surface, Z up); "definition coordinates" are the coordinates in which the structure was
//! defined (AQWA Deck 1), which coincide with FRA when the structure sits at its definition
//! position (`../shared/specs/aqwa-user-force.md` §3).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Scalar type used throughout the mooring model.
pub type Real = f64;
/// A 3-vector (m, m/s, N, N·m or rad depending on context).
pub type Vec3 = Vector3<Real>;
/// A 6-vector: (X, Y, Z, RX, RY, RZ) or force/moment (FX, FY, FZ, MX, MY, MZ).
pub type Vec6 = Vector6<Real>;
/// A 3×3 matrix (rotations, skew matrices).
pub type Mat3 = Matrix3<Real>;
/// A 6×6 matrix (added mass, stiffness).
pub type Mat6 = Matrix6<Real>;

/// Rotation matrix of AQWA's finite Euler angles (rad): rotations about the **fixed** FRA axes
/// in the order RX, then RY, then RZ, i.e. `R = Rz(rz)·Ry(ry)·Rx(rx)`. Its columns are the body
/// (LSA) axes expressed in FRA (`../shared/specs/aqwa-user-force.md` §3, source \[S4\]).
///
/// ```
/// use user_force64::mooring::math::{rotation, Vec3};
/// // A pure yaw of 90° turns the body x axis into FRA +Y.
/// let r = rotation(0.0, 0.0, std::f64::consts::FRAC_PI_2);
/// approx::assert_relative_eq!(r * Vec3::x(), Vec3::y(), epsilon = 1e-12);
/// ```
#[must_use]
pub fn rotation(rx: Real, ry: Real, rz: Real) -> Mat3 {
    let (sx, cx) = rx.sin_cos();
    let (sy, cy) = ry.sin_cos();
    let (sz, cz) = rz.sin_cos();
    let r_x = Mat3::new(1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx);
    let r_y = Mat3::new(cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy);
    let r_z = Mat3::new(cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0);
    r_z * r_y * r_x
}

/// Skew-symmetric matrix `[a]×` such that `[a]× b = a × b`.
#[must_use]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Pose and velocity of one structure at one call, in FRA.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// COG position in FRA (m).
    pub position: Vec3,
    /// Finite Euler angles RX, RY, RZ (rad).
    pub angles: Vec3,
    /// COG translational velocity in FRA (m/s).
    pub linvel: Vec3,
    /// Angular velocity vector ω in FRA components (rad/s), spec §3.
    pub angvel: Vec3,
    /// The structure's COG in definition coordinates (m).
    pub cog: Vec3,
    /// Rotation matrix of `angles` (see [`rotation`]).
    pub rotation: Mat3,
}

impl BodyState {
    /// Builds the state from AQWA's POSITION and VELOCITY columns and the COG (definition axes).
    #[must_use]
    pub fn new(position: &[Real; 6], velocity: &[Real; 6], cog: &[Real; 3]) -> Self {
        let angles = Vec3::new(position[3], position[4], position[5]);
        Self {
            position: Vec3::new(position[0], position[1], position[2]),
            angles,
            linvel: Vec3::new(velocity[0], velocity[1], velocity[2]),
            angvel: Vec3::new(velocity[3], velocity[4], velocity[5]),
            cog: Vec3::new(cog[0], cog[1], cog[2]),
            rotation: rotation(angles.x, angles.y, angles.z),
        }
    }

    /// Lever arm in FRA from the COG to a body point given in definition coordinates:
    /// `R·(x_def − COG)` (m).
    #[must_use]
    pub fn lever(&self, x_def: &Vec3) -> Vec3 {
        self.rotation * (x_def - self.cog)
    }

    /// Position in FRA of a body point given in definition coordinates:
    /// `POS(1:3) + R·(x_def − COG)` (m).
    #[must_use]
    pub fn point(&self, x_def: &Vec3) -> Vec3 {
        self.position + self.lever(x_def)
    }

    /// Velocity in FRA of a body point given in definition coordinates: `v + ω × r` (m/s).
    #[must_use]
    pub fn point_velocity(&self, x_def: &Vec3) -> Vec3 {
        self.linvel + self.angvel.cross(&self.lever(x_def))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rotation_order_is_x_then_y_then_z_about_fixed_axes() {
        // Rotating the body x axis by RY = 90° (about fixed Y) sends it to −Z; a following RZ
        // about fixed Z leaves −Z unchanged. Rx-first order: RX=90° turns body y into +Z.
        let r = rotation(0.0, std::f64::consts::FRAC_PI_2, 0.3);
        assert_relative_eq!(r * Vec3::x(), -Vec3::z(), epsilon = 1e-12);
        let r = rotation(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert_relative_eq!(r * Vec3::y(), Vec3::z(), epsilon = 1e-12);
        // Composition check against a rotation about fixed axes applied in sequence.
        let (a, b, c) = (0.1, -0.2, 0.3);
        let seq = rotation(0.0, 0.0, c) * rotation(0.0, b, 0.0) * rotation(a, 0.0, 0.0);
        assert_relative_eq!(rotation(a, b, c), seq, epsilon = 1e-15);
        let rt = rotation(a, b, c);
        assert_relative_eq!(rt.transpose() * rt, Mat3::identity(), epsilon = 1e-14);
    }

    #[test]
    fn point_velocity_includes_omega_cross_r() {
        let s = BodyState::new(
            &[1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
            &[0.5, 0.0, 0.0, 0.0, 0.0, 0.1],
            &[0.0, 0.0, 0.0],
        );
        let p = Vec3::new(0.0, 10.0, 0.0);
        // ω = 0.1 ẑ, r = 10 ŷ → ω × r = −1 x̂.
        assert_relative_eq!(
            s.point_velocity(&p),
            Vec3::new(-0.5, 0.0, 0.0),
            epsilon = 1e-14
        );
        assert_relative_eq!(s.point(&p), Vec3::new(1.0, 12.0, 3.0), epsilon = 1e-14);
        assert_relative_eq!(skew(&p) * Vec3::x(), p.cross(&Vec3::x()), epsilon = 1e-14);
    }
}
