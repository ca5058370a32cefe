//! `shapes.csv`: every tracked mode's shape at every slice, with the sign that continues the track
//! (docs/timeline.md, "Mode tracking").

use super::TimelineRun;
use clusterflex_structure::eval_row;

/// One row per slice, reported track, body and mesh node: the lateral displacement and the slope of the
/// mass-normalized shape (m/√kg, rad/√kg) times the track's sign, so a track's shape keeps its sign
/// from slice to slice.
pub fn shapes_csv(run: &TimelineRun) -> String {
    let tr = &run.tracking;
    let mut out =
        String::from("time_s,track,body,station_m,displacement_m_per_sqrt_kg,slope_per_sqrt_kg\n");
    for (s, slice) in run.slices.iter().enumerate() {
        for k in 0..tr.n_tracks() {
            let shape = &slice.basis.modes[tr.mode[s][k]].shape;
            let sign = tr.sign[s][k];
            for mesh in &slice.bodies {
                for &x in &mesh.nodes {
                    let (w, theta) = mesh.point_rows(x);
                    out += &format!(
                        "{},{},\"{}\",{x},{},{}\n",
                        slice.time,
                        tr.track_number(s, k),
                        mesh.name,
                        sign * eval_row(&w, shape),
                        sign * eval_row(&theta, shape)
                    );
                }
            }
        }
    }
    out
}
