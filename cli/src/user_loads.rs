//! The built-in user load sources of `environment.loads`: the PD attitude controller as a torque
//! on the root (`pd_attitude`) and by reaction wheels (`wheel_pd`), from their scenario keys.
//!
//! ```json
//! "loads": [{"kind": "wheel_pd", "kp": 0.2, "kd": 3.0, "target_euler_321_deg": [0, 0, 0]}]
//! ```

use std::sync::Arc;

use kane_runtime::attitude::{dcm_from_321, euler_parameters_from_dcm};
use kane_runtime::control::pd::{PdAttitude, PdLaw, WheelPd};
use kane_runtime::loads::user::{LoadSource, ModelInfo};
use kane_runtime::nalgebra::Vector3;
use serde::Deserialize;

/// The keys of both controllers.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PdKeys {
    /// Proportional gain (N m/rad).
    kp: f64,
    /// Derivative gain (N m s/rad).
    kd: f64,
    /// Target attitude of the root relative to `a`, 3-2-1 angles (deg); default aligned.
    #[serde(default)]
    target_euler_321_deg: Option<[f64; 3]>,
    /// Target attitude as Euler parameters, instead of the angles.
    #[serde(default)]
    target_euler_parameters: Option<[f64; 4]>,
    /// Target omega^{ab}, root-frame components (rad/s); default at rest in `a`.
    #[serde(default)]
    target_rates_rad_s: Option<[f64; 3]>,
}

fn law(
    params: &serde_json::Map<String, serde_json::Value>,
    info: &ModelInfo,
) -> Result<PdLaw, String> {
    let keys: PdKeys = serde_json::from_value(serde_json::Value::Object(params.clone()))
        .map_err(|e| e.to_string())?;
    let target = match (keys.target_euler_321_deg, keys.target_euler_parameters) {
        (Some(_), Some(_)) => {
            return Err("give target_euler_321_deg or target_euler_parameters, not both".into())
        }
        (Some(a), None) => euler_parameters_from_dcm(&dcm_from_321(a.map(f64::to_radians))),
        (None, Some(e)) => e,
        (None, None) => [0.0, 0.0, 0.0, 1.0],
    };
    let rates = Vector3::from(keys.target_rates_rad_s.unwrap_or([0.0; 3]));
    PdLaw::new(info, keys.kp, keys.kd, target, rates)
}

/// `pd_attitude`: [`PdAttitude`] from its keys.
pub fn pd_attitude(
    params: &serde_json::Map<String, serde_json::Value>,
    info: &ModelInfo,
) -> Result<Arc<dyn LoadSource>, String> {
    Ok(Arc::new(PdAttitude::new(info, law(params, info)?)?))
}

/// `wheel_pd`: [`WheelPd`] from its keys.
pub fn wheel_pd(
    params: &serde_json::Map<String, serde_json::Value>,
    info: &ModelInfo,
) -> Result<Arc<dyn LoadSource>, String> {
    Ok(Arc::new(WheelPd::new(info, law(params, info)?)?))
}
