//! Scenario files for `kane run`: the schema (JSON, unknown keys are errors) and its checks.
//!
//! ```json
//! {
//!   "name": "rigid body, Az = 5000 km, perturbed",
//!   "model": {"kind": "rigid_body", "params": {"m": 100, "i1": 7.083, "i2": 11.333, "i3": 12.417}},
//!   "reference": {"kind": "halo", "point": "L1", "branch": "northern", "az_km": 5000},
//!   "reference_mode": "integrated",
//!   "initial": {"orientation": {"euler_321_deg": [5, 5, 5]}},
//!   "environment": {"gravity_gradient": true},
//!   "duration": {"revolutions": 2.5},
//!   "tolerances": {"rtol": 1e-10},
//!   "output": {"interval_revolutions": 0.005}
//! }
//! ```
//!
//! See the README for every key. Every problem is an [`Error`] naming the key.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{parse_json, parse_value, Error};

/// A scenario file: the spacecraft, its reference orbit, the initial state, the environment,
/// how long to fly and what to write.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Free-text name, copied into `summary.json`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free-text description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The spacecraft.
    pub model: ModelSpec,
    /// The reference orbit the reference point O flies.
    pub reference: ReferenceSpec,
    /// Whether the reference is integrated alongside or interpolated; default integrated.
    #[serde(default)]
    pub reference_mode: ReferenceMode,
    /// Initial attitude, rates, joint state and offset from O; default all zero/aligned.
    #[serde(default)]
    pub initial: InitialSpec,
    /// Which loads act besides point-mass gravity.
    #[serde(default)]
    pub environment: EnvironmentSpec,
    /// How long to fly.
    pub duration: DurationSpec,
    /// Integrator tolerances and step budget.
    #[serde(default)]
    pub tolerances: TolerancesSpec,
    /// Output sampling interval.
    #[serde(default)]
    pub output: OutputSpec,
    /// Stop and rectification bounds on |delta|.
    #[serde(default)]
    pub stop: StopSpec,
    /// Turn-and-hold corrections of a sail's orbit by its attitude (sail references only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control: Option<ControlSpec>,
}

/// The spacecraft: a registered model and its parameters (SI).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// A registered model name (`rigid_body`, `two_body`, `locked_two_body`, or a user's).
    pub kind: String,
    /// Every parameter of the model by name (SI: kg, kg m^2, m); the frame-rate parameter
    /// (`omega`) is set to Omega = 1/t* and is not given here.
    pub params: BTreeMap<String, f64>,
}

/// The reference orbit.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    deny_unknown_fields,
    try_from = "ReferenceFields"
)]
pub enum ReferenceSpec {
    /// A halo orbit by libration point, branch and Az (km).
    Halo {
        /// Libration point: `L1`, `L2` or `L3`.
        point: String,
        /// `northern` or `southern`: the side of the plane where the orbit's largest |z| lies.
        branch: String,
        /// Out-of-plane amplitude Az (km).
        az_km: f64,
    },
    /// A planar Lyapunov orbit by libration point and Ay (km).
    Lyapunov {
        /// Libration point: `L1`, `L2` or `L3`.
        point: String,
        /// In-plane amplitude Ay (km).
        ay_km: f64,
    },
    /// A solar-sail periodic orbit by libration point and nondimensional a_c.
    Sail {
        /// Libration point: `L1`, `L2` or `L3`.
        point: String,
        /// Characteristic acceleration of the reference sail, nondimensional (L*/t*^2).
        ac: f64,
    },
    /// An explicit nondimensional state; `period` (nondimensional) makes it periodic.
    State {
        /// CR3BP state (x, y, z, x', y', z') at t = 0 relative to the barycenter, rotating
        /// frame a, nondimensional (L*, L*/t*).
        state: Vec<f64>,
        /// Period (t*), if the state is on a periodic orbit.
        #[serde(default)]
        period: Option<f64>,
    },
}

/// `reference` as read: every field of every kind, so that a value of the wrong type is
/// reported at its own key (`reference.az_km`), which serde cannot do inside an enum chosen by
/// a tag; [`ReferenceSpec`]'s conversion then checks that the kind has its fields and no others.
/// A key given as `null` counts as given (`Some(None)`), so it is checked like any other.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ReferenceFields {
    kind: ReferenceKind,
    #[serde(default, deserialize_with = "given")]
    point: Option<Option<String>>,
    #[serde(default, deserialize_with = "given")]
    branch: Option<Option<String>>,
    #[serde(default, deserialize_with = "given")]
    az_km: Option<Option<f64>>,
    #[serde(default, deserialize_with = "given")]
    ay_km: Option<Option<f64>>,
    #[serde(default, deserialize_with = "given")]
    ac: Option<Option<f64>>,
    #[serde(default, deserialize_with = "given")]
    state: Option<Option<Vec<f64>>>,
    #[serde(default, deserialize_with = "given")]
    period: Option<Option<f64>>,
}

/// A key that is present, `null` included.
fn given<'de, D, T>(d: D) -> Result<Option<Option<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<T>::deserialize(d).map(Some)
}

/// The kinds of reference.
#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ReferenceKind {
    Halo,
    Lyapunov,
    Sail,
    State,
}

impl TryFrom<ReferenceFields> for ReferenceSpec {
    type Error = String;
    fn try_from(f: ReferenceFields) -> Result<ReferenceSpec, String> {
        let (kind, allowed): (&str, &[&str]) = match f.kind {
            ReferenceKind::Halo => ("halo", &["point", "branch", "az_km"]),
            ReferenceKind::Lyapunov => ("lyapunov", &["point", "ay_km"]),
            ReferenceKind::Sail => ("sail", &["point", "ac"]),
            ReferenceKind::State => ("state", &["state", "period"]),
        };
        let given = [
            ("point", f.point.is_some()),
            ("branch", f.branch.is_some()),
            ("az_km", f.az_km.is_some()),
            ("ay_km", f.ay_km.is_some()),
            ("ac", f.ac.is_some()),
            ("state", f.state.is_some()),
            ("period", f.period.is_some()),
        ];
        if let Some((key, _)) = given.iter().find(|(k, g)| *g && !allowed.contains(k)) {
            return Err(format!(
                "`{key}` is not a key of a {kind} reference (its keys: {})",
                allowed.join(", ")
            ));
        }
        fn needs<T>(kind: &str, key: &str, v: Option<Option<T>>) -> Result<T, String> {
            v.flatten()
                .ok_or_else(|| format!("a {kind} reference needs `{key}`"))
        }
        Ok(match f.kind {
            ReferenceKind::Halo => ReferenceSpec::Halo {
                point: needs(kind, "point", f.point)?,
                branch: needs(kind, "branch", f.branch)?,
                az_km: needs(kind, "az_km", f.az_km)?,
            },
            ReferenceKind::Lyapunov => ReferenceSpec::Lyapunov {
                point: needs(kind, "point", f.point)?,
                ay_km: needs(kind, "ay_km", f.ay_km)?,
            },
            ReferenceKind::Sail => ReferenceSpec::Sail {
                point: needs(kind, "point", f.point)?,
                ac: needs(kind, "ac", f.ac)?,
            },
            ReferenceKind::State => ReferenceSpec::State {
                state: needs(kind, "state", f.state)?,
                period: f.period.flatten(),
            },
        })
    }
}

/// How the reference state is obtained during a run.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceMode {
    /// Integrated alongside the spacecraft (the paper's way).
    #[default]
    Integrated,
    /// Interpolated from the stored periodic reference trajectory.
    Stored,
}

/// Initial state of the spacecraft relative to the a-frame and the reference point.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Orientation of b relative to a; default aligned.
    #[serde(default)]
    pub orientation: OrientationSpec,
    /// omega^{a b}; default zero.
    #[serde(default)]
    pub angular_velocity: AngularVelocitySpec,
    /// Joint coordinates and speeds by name with their unit: `<angle>_deg` and
    /// `<speed>_rad_s` for revolute joints, `<displacement>_m` and `<speed>_m_s` for prismatic
    /// ones (`{"beta_deg": 0, "u4_rad_s": 10}`), `<child>_euler_parameters` \[4\],
    /// `<child>_euler_321_deg` or `<child>_euler_323_deg` \[3\] and `<child>_rad_s` \[3\] for
    /// spherical ones (`crate::joints`); every other joint slot starts at zero, a spherical
    /// joint aligned.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub joints: BTreeMap<String, JointValue>,
    /// delta = r^{G*/O} in a components (km); default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_km: Option<Vec<f64>>,
    /// d^a/dt delta in a components (m/s); default zero (G* moves with O).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_velocity_m_s: Option<Vec<f64>>,
    /// The root's linear speeds d^n/dt r^{B*/O} in root-frame components (m/s), instead of
    /// `relative_velocity_m_s`; zero is the paper's literal initial state (B* moving with O).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_speeds_m_s: Option<Vec<f64>>,
}

/// The value of an `initial.joints` key: a number (a revolute or prismatic joint's coordinate
/// or speed) or a list (a spherical joint's orientation or rates).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(
    untagged,
    expecting = "a number, or a list of numbers for a spherical joint"
)]
pub enum JointValue {
    /// One coordinate or speed.
    Number(f64),
    /// Euler parameters, angles or rates.
    Numbers(Vec<f64>),
}

impl From<f64> for JointValue {
    fn from(x: f64) -> Self {
        JointValue::Number(x)
    }
}

/// Exactly one of the three, or none for "aligned with a".
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct OrientationSpec {
    /// Euler parameters (e1, e2, e3, e4) of b relative to a, `e4` the scalar part; unit norm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub euler_parameters: Option<Vec<f64>>,
    /// 3-2-1 (theta, phi, psi) in degrees, C_ab = R3 R2 R1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub euler_321_deg: Option<Vec<f64>>,
    /// 3-2-3 (alpha, zeta, gamma) in degrees, C_ab = R3 R2 R3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub euler_323_deg: Option<Vec<f64>>,
}

/// omega^{a b}: body-frame components, or a spin rate about one body axis; none for zero.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AngularVelocitySpec {
    /// omega^{a b} in body-frame components (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_rad_s: Option<Vec<f64>>,
    /// Spin rate about body axis `spin_axis` (rad/s), instead of `body_rad_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_rad_s: Option<f64>,
    /// Body axis of `spin_rad_s`: 1, 2 or 3 (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_axis: Option<u8>,
    /// Add the sunlight frame's rate relative to a (-W_l/t* about a3), so a sail normal set
    /// along a sunlight-fixed direction keeps following it (paper Section VI.II).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub track_sunlight: bool,
}

/// Which loads act besides point-mass gravity of Earth and Moon (which always does).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// Gravity-gradient torque from Earth and Moon (default true).
    #[serde(default = "yes")]
    pub gravity_gradient: bool,
    /// The spacecraft's sail (each body's first axis a sail normal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sail: Option<SailSpec>,
    /// Registered user load sources (controllers, motors) acting besides these.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<LoadSpec>,
}

/// One user load source: its registered name and its own parameters.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LoadSpec {
    /// The registered name (`pd_attitude`, `wheel_pd`, or a user's).
    pub kind: String,
    /// Every other key, for the source to read.
    #[serde(flatten)]
    pub params: serde_json::Map<String, serde_json::Value>,
}

fn yes() -> bool {
    true
}

impl Default for EnvironmentSpec {
    fn default() -> Self {
        EnvironmentSpec {
            gravity_gradient: true,
            sail: None,
            loads: Vec::new(),
        }
    }
}

/// The spacecraft's ideal two-sided sail.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SailSpec {
    /// Nondimensional characteristic acceleration.
    pub ac: f64,
}

/// How long to fly: exactly one of the two.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DurationSpec {
    /// Periods of the reference orbit (periodic references only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub revolutions: Option<f64>,
    /// Days of 86 400 s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub days: Option<f64>,
}

/// Integrator tolerances (absolute ones by kind of state component) and step budget.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TolerancesSpec {
    /// Relative tolerance of every component (default 1e-10).
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Reference state (nondimensional).
    #[serde(default = "default_atol_reference")]
    pub atol_reference: f64,
    /// Euler parameters, joint angles (rad) and angular speeds (rad/s).
    #[serde(default = "default_atol_attitude")]
    pub atol_attitude: f64,
    /// delta (m) and the root's velocity relative to O (m/s).
    #[serde(default = "default_atol_translation")]
    pub atol_translation: f64,
    /// Step budget for the whole run.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
}

fn default_rtol() -> f64 {
    1e-10
}
fn default_atol_reference() -> f64 {
    1e-13
}
fn default_atol_attitude() -> f64 {
    1e-12
}
fn default_atol_translation() -> f64 {
    1e-6
}
fn default_max_steps() -> usize {
    50_000_000
}

impl Default for TolerancesSpec {
    fn default() -> Self {
        TolerancesSpec {
            rtol: default_rtol(),
            atol_reference: default_atol_reference(),
            atol_attitude: default_atol_attitude(),
            atol_translation: default_atol_translation(),
            max_steps: default_max_steps(),
        }
    }
}

/// Output sampling: at most one of the two; default 1000 intervals over the run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Sampling interval in periods of the reference orbit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval_revolutions: Option<f64>,
    /// Sampling interval (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval_s: Option<f64>,
}

/// Bounds on |delta| = |r^{G*/O}| that stop the run or re-base the reference.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Stop when |delta| exceeds this (km).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_delta_km: Option<f64>,
    /// Re-base the reference on G* when |delta| exceeds this (km); integrated reference only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rectify_above_km: Option<f64>,
}

/// Turn-and-hold corrections (paper Section VI.III-VI.IV): the sail normal b1 is turned at
/// patch times and held fixed in the sunlight frame in between. Times in revolutions of the
/// reference orbit from its epoch.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControlSpec {
    /// One correction window: fly uncorrected to `start_revolutions`, design the normals that
    /// bring G* into the box around the reference at `end_revolutions`, fly them.
    TurnAndHold {
        /// `decoupled` (the paper's point-mass design) or `coupled` (designed in the coupled
        /// model); default decoupled.
        #[serde(default)]
        design_model: DesignModelSpec,
        /// Start of the window (revolutions).
        start_revolutions: f64,
        /// End of the window (revolutions).
        end_revolutions: f64,
        /// Intermediate patch points (default 7, as in the paper).
        #[serde(default = "seven")]
        patch_points: usize,
        /// Box around the reference state at the window's end.
        #[serde(default, rename = "box")]
        half_widths: BoxSpec,
        /// Designs in all: the first, then a re-design from the coupled state at each
        /// following patch point up to this many (default 1).
        #[serde(default = "one")]
        iterations: usize,
    },
    /// Receding-horizon station keeping for the rest of the run.
    StationKeeping {
        /// `decoupled` or `coupled`; default decoupled.
        #[serde(default)]
        design_model: DesignModelSpec,
        /// First re-plan (revolutions; default 0).
        #[serde(default)]
        start_revolutions: f64,
        /// Look-ahead of each design (revolutions).
        horizon_revolutions: f64,
        /// Time between re-plans and between a design's patch points (revolutions).
        patch_spacing_revolutions: f64,
        /// Box around each design's target.
        #[serde(default, rename = "box")]
        half_widths: BoxSpec,
    },
}

fn seven() -> usize {
    7
}

fn one() -> usize {
    1
}

/// Which model designs the corrections.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DesignModelSpec {
    /// The paper's point-mass turn-and-hold model.
    #[default]
    Decoupled,
    /// The coupled orbit-attitude model.
    Coupled,
}

/// Half-widths of the box around a target state, per component, `a` frame.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Position half-width (km; default 20).
    pub position_km: f64,
    /// Velocity half-width (m/s; default 0.1).
    pub velocity_m_s: f64,
}

impl Default for BoxSpec {
    fn default() -> Self {
        BoxSpec {
            position_km: 20.0,
            velocity_m_s: 0.1,
        }
    }
}

impl Scenario {
    /// Parses a scenario; a type error names the key path (`initial.joint.rate_rad_s: ...`).
    pub fn from_json(text: &str) -> Result<Scenario, Error> {
        parse_json(text, "scenario file")
    }

    /// A scenario from a JSON document a program built (`what` says which: a sweep's run).
    pub fn from_value(doc: serde_json::Value, what: &str) -> Result<Scenario, Error> {
        parse_value(doc, what)
    }

    /// The scenario as pretty-printed JSON (what `from_json` reads back).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scenario serialises")
    }
}
