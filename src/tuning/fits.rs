//! The fitted numbers of the landmark models' fits ([`super::LandmarkFit`]), as the scripts
//! that fit them print them: pose weights (one row of [`POSE_TERMS`] per feature and view) and
//! spreads. Each block says which script wrote it; `scripts/gaze/two_views.py`'s docstring
//! says how the frames were made. Refitting means pasting a script's output here.

use super::POSE_TERMS;

// Written by `scripts/gaze/fit_pose.py` (its docstring says how the frames were made).
pub(super) const COEF_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2743, 0.04435, -0.3481, -0.1785, 0.648, 0.4673, 0.1422, 0.1245, -0.2508, -0.4542, 0.1544,
];
pub(super) const COEF_VERTICAL: [f32; POSE_TERMS] = [
    0.1251, 0.1036, -0.07818, 0.1464, -1.804, -0.4984, 1.275, 0.3693, 0.295, 0.263, 0.4027,
];
pub(super) const COEF_OPENNESS: [f32; POSE_TERMS] = [
    -0.06434, 0.01893, 0.1495, 0.1483, -0.1177, -0.6335, 0.02574, -0.05748, 0.03682, -0.4911,
    -0.2371,
];
pub(super) const COEF_BROW: [f32; POSE_TERMS] = [
    0.1154, -0.1145, -0.04737, -0.03097, -0.2222, -0.3275, 0.2347, 0.01779, 0.3628, 0.1247,
    -0.03755,
];

// `fit_pose.py`'s nuisance grid (`LandmarkFit::nuisance_sd`).
pub(super) const NUISANCE_SD: [f32; 4] = [0.02, 0.02, 0.01, 0.003];

// Written by `scripts/gaze/fit_pose.py --eye`.
pub(super) const COEF_EYE_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2563, -0.005636, -0.4502, -0.5342, 1.209, 0.406, -0.1435, 0.01344, -0.3818, 0.4057, -0.3795,
];
pub(super) const COEF_EYE_VERTICAL: [f32; POSE_TERMS] = [
    0.04922, 0.04121, -0.05285, 0.1688, -0.5482, -0.02572, 0.4217, 0.2007, 0.1267, 0.1915, 0.4304,
];
pub(super) const COEF_EYE_OPENNESS: [f32; POSE_TERMS] = [
    -0.06629, 0.0172, 0.1975, 0.1811, -0.1719, -0.85, 0.04746, -0.08044, 0.04058, -0.5077, -0.2194,
];
pub(super) const COEF_EYE_BROW: [f32; POSE_TERMS] = [
    0.1133, -0.1148, -0.04594, -0.01371, -0.2076, -0.4135, 0.2396, 0.00345, 0.3574, 0.1415,
    -0.01307,
];

// Written by `scripts/gaze/two_views.py --prefix ATTENTION_ --from-means` (the single face
// mesh with attention; its docstring says how the frames were made).
pub(super) const COEF_ATTENTION_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.4433, 0.03998, -0.249, -0.172, -0.3923, -0.1497, 0.354, 0.2438, -0.1775, -0.7326, 0.1506,
];
pub(super) const COEF_ATTENTION_VERTICAL: [f32; POSE_TERMS] = [
    0.03839, 0.01806, -0.006058, 0.2578, -0.2829, 1.156, 0.5761, 0.3716, -0.1339, -0.03189, 0.1652,
];
pub(super) const COEF_ATTENTION_OPENNESS: [f32; POSE_TERMS] = [
    -0.0809, -0.01178, 0.3949, 0.007929, 0.1076, -2.116, 0.268, 0.02086, -0.04345, 0.0567, -1.052,
];
pub(super) const COEF_ATTENTION_BROW: [f32; POSE_TERMS] = [
    0.08552, -0.1508, -0.01415, -0.03168, -0.2198, -0.5088, -0.04228, -0.1911, 0.1999, -0.01665,
    -0.2603,
];
pub(super) const COEF_ATTENTION_EYE_HORIZONTAL: [f32; POSE_TERMS] = [
    -0.2254, -0.02255, -0.1532, -0.1461, 0.212, -0.4932, 0.1648, 0.04218, -0.06721, -0.3028, 0.4742,
];
pub(super) const COEF_ATTENTION_EYE_VERTICAL: [f32; POSE_TERMS] = [
    -0.005487, 0.05889, -0.1393, 0.1008, 0.1756, -0.1941, 0.1736, 0.1244, -0.07492, -0.3535, 0.188,
];
pub(super) const COEF_ATTENTION_EYE_OPENNESS: [f32; POSE_TERMS] = [
    -0.08764, -0.01364, 0.4612, 0.3, -0.2731, -2.269, 0.2676, 0.01536, -0.04028, 0.09311, -1.111,
];
pub(super) const COEF_ATTENTION_EYE_BROW: [f32; POSE_TERMS] = [
    0.08515, -0.1508, 0.01276, 0.04211, -0.1576, -0.6882, -0.03967, -0.1924, 0.2006, -0.01709,
    -0.2696,
];
pub(super) const ATTENTION_NUISANCE_SD: [f32; 4] = [0.02, 0.02, 0.02, 0.003];
pub(super) const ATTENTION_EYE_NUISANCE_SD_BY_ACTION: [[f32; 4]; 10] = [
    [0.01136, 0.01741, 0.01856, 0.002811],
    [0.02226, 0.01876, 0.02253, 0.003148],
    [0.0196, 0.02046, 0.01828, 0.003191],
    [0.02499, 0.01987, 0.01929, 0.002791],
    [0.02609, 0.0251, 0.02441, 0.003242],
    [0.03098, 0.02811, 0.02985, 0.003657],
    [0.0123, 0.01721, 0.01343, 0.002929],
    [0.01336, 0.01623, 0.0171, 0.002732],
    [0.01355, 0.01519, 0.01428, 0.002566],
    [0.0146, 0.0179, 0.01668, 0.002776],
];

// Written by `scripts/gaze/two_views.py --nuisance 0.02,0.02,0.01,0.003` on the frames the
// face mesh and iris models' weights above were fitted on (it reproduces those weights).
pub(super) const EYE_NUISANCE_SD_BY_ACTION: [[f32; 4]; 10] = [
    [0.01476, 0.02187, 0.009905, 0.003259],
    [0.0223, 0.02018, 0.01047, 0.00316],
    [0.0153, 0.02197, 0.01127, 0.002532],
    [0.01677, 0.01758, 0.008879, 0.003101],
    [0.02995, 0.02187, 0.01112, 0.002628],
    [0.02375, 0.01829, 0.006864, 0.002967],
    [0.02402, 0.01978, 0.008362, 0.00305],
    [0.01617, 0.01892, 0.008378, 0.00274],
    [0.01431, 0.01857, 0.007995, 0.003483],
    [0.01628, 0.02039, 0.01455, 0.002953],
];
