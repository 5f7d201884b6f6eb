//! The typed inputs and outputs of the core: per structure a [`Pose`], a [`Velocity`] and a
//! [`Cog`] in, a [`Wrench`] and an [`AddedMass`] out. All `f64`, SI units.
//!
//! Frames: FRA is the fixed reference frame of the hydrodynamic model (origin on the mean free
//! surface, Z up); angles are the finite Euler angles about the fixed FRA axes applied X, then
//! Y, then Z (see [`super::math::rotation`]). "Definition coordinates" are the coordinates in
//! which the structure was defined; they coincide with FRA at the definition position.

use super::math::{Mat6, Real};

/// The pose of one structure: its COG's position and its orientation, in FRA.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// COG position along FRA X (m).
    pub surge: Real,
    /// COG position along FRA Y (m).
    pub sway: Real,
    /// COG position along FRA Z (m).
    pub heave: Real,
    /// Euler angle about FRA X (rad).
    pub roll: Real,
    /// Euler angle about FRA Y (rad).
    pub pitch: Real,
    /// Euler angle about FRA Z (rad).
    pub yaw: Real,
}

/// The velocity of one structure: its COG's translational velocity and its angular velocity
/// vector, both in FRA components.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Velocity {
    /// COG velocity along FRA X (m/s).
    pub surge: Real,
    /// COG velocity along FRA Y (m/s).
    pub sway: Real,
    /// COG velocity along FRA Z (m/s).
    pub heave: Real,
    /// Angular velocity about FRA X (rad/s).
    pub roll: Real,
    /// Angular velocity about FRA Y (rad/s).
    pub pitch: Real,
    /// Angular velocity about FRA Z (rad/s).
    pub yaw: Real,
}

/// The centre of gravity of one structure in its definition coordinates (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cog {
    /// X (m).
    pub x: Real,
    /// Y (m).
    pub y: Real,
    /// Z (m).
    pub z: Real,
}

/// Everything the core needs about one structure at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StructureState {
    /// Position and orientation (m, rad; FRA).
    pub pose: Pose,
    /// Velocity (m/s, rad/s; FRA).
    pub velocity: Velocity,
    /// Centre of gravity (m; definition coordinates).
    pub cog: Cog,
}

/// The `[surge, sway, heave, roll, pitch, yaw]` array form shared by [`Pose`] and
/// [`Velocity`] (one implementation for both six-DOF types).
macro_rules! six_dof_array {
    ($t:ty) => {
        impl $t {
            /// `[surge, sway, heave, roll, pitch, yaw]`.
            #[must_use]
            pub fn to_array(&self) -> [Real; 6] {
                [
                    self.surge, self.sway, self.heave, self.roll, self.pitch, self.yaw,
                ]
            }

            /// From `[surge, sway, heave, roll, pitch, yaw]`.
            #[must_use]
            pub fn from_array(a: [Real; 6]) -> Self {
                Self {
                    surge: a[0],
                    sway: a[1],
                    heave: a[2],
                    roll: a[3],
                    pitch: a[4],
                    yaw: a[5],
                }
            }
        }
    };
}

six_dof_array!(Pose);
six_dof_array!(Velocity);

impl Cog {
    /// `[x, y, z]`.
    #[must_use]
    pub fn to_array(&self) -> [Real; 3] {
        [self.x, self.y, self.z]
    }

    /// From `[x, y, z]`.
    #[must_use]
    pub fn from_array(a: [Real; 3]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            z: a[2],
        }
    }
}

impl StructureState {
    /// True when every component is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.pose
            .to_array()
            .iter()
            .chain(&self.velocity.to_array())
            .chain(&self.cog.to_array())
            .all(|x| x.is_finite())
    }
}

/// The force and moment the moorings apply to one structure, at its COG, in FRA.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force along FRA X (N).
    pub fx: Real,
    /// Force along FRA Y (N).
    pub fy: Real,
    /// Force along FRA Z (N).
    pub fz: Real,
    /// Moment about FRA X through the COG (N·m).
    pub mx: Real,
    /// Moment about FRA Y through the COG (N·m).
    pub my: Real,
    /// Moment about FRA Z through the COG (N·m).
    pub mz: Real,
}

impl Wrench {
    /// `[fx, fy, fz, mx, my, mz]`.
    #[must_use]
    pub fn to_array(&self) -> [Real; 6] {
        [self.fx, self.fy, self.fz, self.mx, self.my, self.mz]
    }

    /// Adds `w` (`[fx, fy, fz, mx, my, mz]`) component by component.
    pub fn add(&mut self, w: &[Real; 6]) {
        self.fx += w[0];
        self.fy += w[1];
        self.fz += w[2];
        self.mx += w[3];
        self.my += w[4];
        self.mz += w[5];
    }
}

/// The added mass the moorings contribute to one structure: a 6×6 matrix about the COG in FRA
/// axes (kg, kg·m, kg·m²), rows and columns ordered surge, sway, heave, roll, pitch, yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedMass(pub Mat6);

impl Default for AddedMass {
    fn default() -> Self {
        Self(Mat6::zeros())
    }
}

/// What the core returns for one structure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StructureLoad {
    /// Force and moment at the COG (N, N·m; FRA).
    pub wrench: Wrench,
    /// Added mass about the COG (FRA axes).
    pub added_mass: AddedMass,
}

impl StructureLoad {
    /// True when every component of the wrench is finite.
    #[must_use]
    pub fn wrench_is_finite(&self) -> bool {
        self.wrench.to_array().iter().all(|x| x.is_finite())
    }

    /// True when every entry of the added mass is finite.
    #[must_use]
    pub fn added_mass_is_finite(&self) -> bool {
        self.added_mass.0.iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_dof_arrays_round_trip() {
        let a = [1.0, 2.0, 3.0, 0.1, -0.2, 0.3];
        assert_eq!(Pose::from_array(a).to_array(), a);
        assert_eq!(Velocity::from_array(a).to_array(), a);
        assert_eq!(Pose::from_array(a).sway, 2.0);
        assert_eq!(Velocity::from_array(a).yaw, 0.3);
    }
}
