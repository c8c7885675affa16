//! The physics tests, one module per area, in one test binary (the snapshots stay in their
//! own, since insta names snapshot files by module path).

mod bodies;
mod coupled;
mod guards;
mod inertia_products;
mod jacobian;
mod jacobian_by_differences;
mod joint_forces;
mod lagrange_chains;
mod mass_scaling;
mod prepared;
mod rigid_body_euler;
mod stability;
mod torque_free;
mod turn_and_hold_coupled;
mod user_loads;
