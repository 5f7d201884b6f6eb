//! With a constant-output FIS (friction, limits and ramp off) the returned force must be the
//! linear spring-damper the legs' geometry implies: K = k·JᵀJ, C = c·JᵀJ with J's rows
//! [u_iᵀ, (r_i × u_i)ᵀ]. K is checked against central finite differences of the forces the
//! real cdylib returns (1 mm / 1 mrad), C against the force at a velocity; the expected
//! matrices are computed here from the configuration's joint coordinates, independently of
//! the plugin's code. Tolerance: relative error ≤ 1e-4 per column (issue #3).

mod abi_support;

use abi_support::*;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Explicit, deliberately irregular joints (pad: definition coordinates; base: FRA).
const PAD: [[f64; 3]; 6] = [
    [31.0, 12.0, 2.0],
    [29.0, 12.0, 2.5],
    [30.5, 12.0, 4.0],
    [28.0, 12.0, 3.0],
    [32.0, 12.0, 3.5],
    [30.0, 12.0, 1.5],
];
const BASE: [[f64; 3]; 6] = [
    [33.0, 15.0, 1.0],
    [27.5, 15.5, 1.5],
    [31.0, 14.5, 6.0],
    [26.0, 15.0, 4.5],
    [34.0, 15.2, 3.0],
    [29.0, 14.8, -0.5],
];
/// Structure 2's COG (definition coordinates = FRA at MODE 0).
const COG2: [f32; 3] = [2.5, -1.0, 4.0];
const C_RANGE: [f64; 2] = [1.0e4, 9.0e4];
const K_RANGE: [f64; 2] = [2.0e5, 1.2e6];
const DAMP: f64 = 0.3;
const RES: f64 = 0.6;

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// J^T J from the joints at the definition position.
fn jtj() -> Matrix6<f64> {
    let cog = Vector3::new(f64::from(COG2[0]), f64::from(COG2[1]), f64::from(COG2[2]));
    let mut m = Matrix6::zeros();
    for i in 0..6 {
        let d = v(PAD[i]) - v(BASE[i]);
        let u = d / d.norm();
        let r = v(PAD[i]) - cog;
        let m_arm = r.cross(&u);
        let row = Vector6::new(u.x, u.y, u.z, m_arm.x, m_arm.y, m_arm.z);
        m += row * row.transpose();
    }
    m
}

fn setup(dir: &std::path::Path) {
    std::fs::write(dir.join("const.fis"), constant_fis(DAMP, RES)).unwrap();
    let j = |a: &[[f64; 3]; 6]| serde_json::to_string(&a.to_vec()).unwrap();
    let cfg = format!(
        r##"{{"ramp_time": 0, "limits": false,
 "controller": {{"mode": "fis", "fis": "const.fis", "damping_range": {:?}, "stiffness_range": {:?}}},
 "log": {{"dir": "{}", "csv": false}},
 "platforms": [{{"name": "test", "structure": 2, "pad_centre": [30, 12, 3], "pad_normal": [0, -1, 0],
   "pad_joints": {}, "base_joints": {}, "friction": {{"force": 0}}}}]}}"##,
        C_RANGE,
        K_RANGE,
        dir.display(),
        j(&PAD),
        j(&BASE)
    );
    let p = dir.join("fuzzymoor.json");
    std::fs::write(&p, cfg).unwrap();
    set_env("FUZZYMOOR_CONFIG", &p);
}

#[test]
fn force_is_the_linear_spring_damper_of_the_leg_geometry() {
    let _g = serial();
    let d = temp_dir("linear");
    set_env("FUZZYMOOR_LOG_DIR", &d);
    setup(&d);
    let cogs = [[0.0f32, 0.0, 0.0], COG2];
    let mut c0 = Call::new(0, &cogs);
    assert_eq!(
        c0.run(),
        0,
        "{}",
        last_line(&d.join("fuzzymoor-fallback.log"))
    );
    let k = K_RANGE[0] + RES * (K_RANGE[1] - K_RANGE[0]);
    let c = C_RANGE[0] + DAMP * (C_RANGE[1] - C_RANGE[0]);
    let a = jtj();
    let k_expected = a * k;
    let c_expected = a * c;

    let eval = |pos: &[f32; 6], vel: &[f32; 6]| -> Vector6<f64> {
        let mut m = Call::new(1, &cogs);
        m.stage = 2; // a trial evaluation: commits nothing
        m.position[6..12].copy_from_slice(pos);
        m.velocity[6..12].copy_from_slice(vel);
        assert_eq!(m.run(), 0);
        assert!(
            m.force[..6].iter().all(|x| *x == 0.0),
            "structure 1 untouched"
        );
        assert!(m.addmass.iter().all(|x| *x == 0.0));
        Vector6::from_iterator(m.force[6..12].iter().map(|x| f64::from(*x)))
    };
    let x0 = [COG2[0], COG2[1], COG2[2], 0.0, 0.0, 0.0];
    let f0 = eval(&x0, &[0.0; 6]);
    assert!(f0.norm() < 1e-3, "zero force at the balance pose: {f0}");
    let mut worst: f64 = 0.0;
    for j in 0..6 {
        let h = 1.0e-3; // 1 mm or 1 mrad
        let (mut xp, mut xm) = (x0, x0);
        xp[j] = (f64::from(x0[j]) + h) as f32;
        xm[j] = (f64::from(x0[j]) - h) as f32;
        // The step actually applied is the f32 difference.
        let step = f64::from(xp[j]) - f64::from(xm[j]);
        let col = -(eval(&xp, &[0.0; 6]) - eval(&xm, &[0.0; 6])) / step;
        let exp = k_expected.column(j);
        let rel = (col - exp).norm() / exp.norm();
        worst = worst.max(rel);
        assert!(
            rel <= 1e-4,
            "stiffness column {j}: rel. error {rel:e}\n fd  {col}\n exp {exp}"
        );

        let mut vel = [0.0f32; 6];
        vel[j] = if j < 3 { 0.25 } else { 0.01 };
        let col = -eval(&x0, &vel) / f64::from(vel[j]);
        let exp = c_expected.column(j);
        let rel = (col - exp).norm() / exp.norm();
        assert!(
            rel <= 1e-4,
            "damping column {j}: rel. error {rel:e}\n got {col}\n exp {exp}"
        );
    }
    eprintln!("worst stiffness column relative error {worst:e}");
    let mut e = Call::new(99, &cogs);
    assert_eq!(e.run(), 0);
}
