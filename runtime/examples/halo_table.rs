//! Print the paper's L1 northern halo sizes (Az = 500 .. 70 000 km) with x0, z0, y'0, period
//! and stability index, as a Markdown table.
//!
//! `cargo run --release -p kane-runtime --example halo_table`

use kane_runtime::constants::L_STAR_KM;
use kane_runtime::cr3bp::{halo_curve, halo_member, Branch, Cr3bp, LibrationPoint};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = Cr3bp::default();
    let sizes = [500.0, 1000.0, 5000.0, 10_000.0, 50_000.0, 70_000.0];
    let curve = halo_curve(&model, LibrationPoint::L1, 70_000.0 / L_STAR_KM)?;
    println!("| Az (km) | x0 | z0 | y'0 | period | nu | closure | Jacobi drift |");
    println!("|---|---|---|---|---|---|---|---|");
    for az in sizes {
        let o = halo_member(&curve, LibrationPoint::L1, Branch::Northern, az / L_STAR_KM)?;
        let s = o.state0;
        println!(
            "| {az} | {:.12} | {:.12} | {:.12} | {:.12} | {:.6} | {:.1e} | {:.1e} |",
            s[0], s[2], s[4], o.period, o.stability_index, o.closure_error, o.jacobi_drift
        );
    }
    Ok(())
}
