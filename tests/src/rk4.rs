//! Classical fourth-order Runge-Kutta with a fixed step, on plain vectors.

/// Integrates `x' = f(t, x)` from `t0` over `steps` steps of size `h`, calling `observe` after
/// every step.
pub fn integrate(
    f: &mut dyn FnMut(f64, &[f64]) -> Vec<f64>,
    x0: &[f64],
    t0: f64,
    h: f64,
    steps: usize,
    observe: &mut dyn FnMut(f64, &[f64]),
) -> Vec<f64> {
    let mut x = x0.to_vec();
    let mut t = t0;
    let axpy = |x: &[f64], a: f64, k: &[f64]| -> Vec<f64> {
        x.iter().zip(k).map(|(xi, ki)| xi + a * ki).collect()
    };
    for _ in 0..steps {
        let k1 = f(t, &x);
        let k2 = f(t + h / 2.0, &axpy(&x, h / 2.0, &k1));
        let k3 = f(t + h / 2.0, &axpy(&x, h / 2.0, &k2));
        let k4 = f(t + h, &axpy(&x, h, &k3));
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += h;
        observe(t, &x);
    }
    x
}
