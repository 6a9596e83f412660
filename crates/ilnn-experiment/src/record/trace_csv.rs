//! A trial's trace as CSV (`trace_*.csv`).

use ilnn_core::Trace;

use crate::error::Result;
use crate::record::tracked::Tracked;

/// A trace as CSV: `t, q_des0.., q0.., qd_des0.., qd0.., u0.., state0..` in joint space and
/// `t, p_des0.., p0.., pd_des0.., pd0.., u0.., state0..` in task space ([`Tracked::symbol`]; `state*`: the
/// state after the tracked `[p; ṗ]`, i.e. the joints `[q; q̇]` of a task-space plant) per sample (the last
/// sample has no `u`).
pub fn trace_csv(trace: &Trace, tracked: Tracked) -> Result<Vec<u8>> {
    let (dof, m, s) = (trace.tracked, trace.m, tracked.symbol());
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["t".to_string()];
    header.extend((0..dof).map(|j| format!("{s}_des{j}")));
    header.extend((0..dof).map(|j| format!("{s}{j}")));
    header.extend((0..dof).map(|j| format!("{s}d_des{j}")));
    header.extend((0..dof).map(|j| format!("{s}d{j}")));
    header.extend((0..m).map(|j| format!("u{j}")));
    header.extend((0..trace.extra_dim).map(|j| format!("state{j}")));
    w.write_record(&header)?;
    for k in 0..trace.samples() {
        let mut row = vec![format!("{}", k as f64 * trace.period)];
        row.extend(trace.q_des[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.q[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.qd_des[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        row.extend(trace.qd[k * dof..(k + 1) * dof].iter().map(|v| v.to_string()));
        if (k + 1) * m <= trace.u.len() {
            row.extend(trace.u[k * m..(k + 1) * m].iter().map(|v| v.to_string()));
        } else {
            row.extend((0..m).map(|_| String::new()));
        }
        let e = trace.extra_dim;
        row.extend(trace.extra[k * e..(k + 1) * e].iter().map(|v| v.to_string()));
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}
