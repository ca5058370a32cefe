//! Structural loads along every body by force summation (docs/loads.md): shear V, bending moment M and
//! axial load N at chosen stations, the forces in every connection, the equivalent axial line load and
//! the envelopes of a run, with the mode-displacement form (−EI w″ and its derivative, k Δ + c Δ̇) beside
//! them as a check.
//!
//! Every force on a body is an [`Item`]: a body-frame force (F₁ along e₁, F₂ along e₂) at a point
//! (A, B) from the structure CG, with a pure moment C, at a body station. The applied forces (thrust,
//! aerodynamics, drag, gravity) and the inertia forces −m r̈ of every mass (the distributed structure at
//! Gauss points, point masses and their pitch inertia, slosh masses, moving engine masses) come from the
//! model's own equations (`linear` for the linear model, `nonlinear` for the nonlinear one), so each
//! body's items balance exactly where the equations say the vehicle does. The loads at a station are
//! those the aft part exerts on the part forward of the station.
//!
//! Bending loads are per plane ([`PLANES`]: the planar model has the pitch plane only), so a second
//! bending plane adds a plane, not new fields.

mod linear;
mod nonlinear;

use crate::error::DynamicsError;
use crate::model::{CoupledModel, GAUSS_4};
use clusterflex_model::{ConnectionKind, Vehicle};
use clusterflex_structure::{difference, dot, element, eval_row, BeamModelKind, DofRow};

pub(crate) use linear::linear_loads;
use linear::AeroMoments;
pub(crate) use nonlinear::{sample_loads as nonlinear_sample_loads, Scratch as LoadScratch};

/// Default number of load stations per body (nose and tail included).
pub const DEFAULT_STATIONS_PER_BODY: usize = 20;

/// The bending planes whose shear and moment are recovered, in the order of [`PlaneLoads`] vectors.
pub const PLANES: [&str; 1] = ["pitch"];

/// Where loads are recovered.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadStations {
    /// At most this many mesh nodes per body, evenly thinned, nose and tail included (at least 2).
    Nodes(usize),
    /// These body stations (m from each body's nose), one list per body in `Vehicle::bodies` order.
    Given(Vec<Vec<f64>>),
}

impl Default for LoadStations {
    fn default() -> Self {
        LoadStations::Nodes(DEFAULT_STATIONS_PER_BODY)
    }
}

/// A body-frame force on a body: F₁ along e₁ (toward the nose), F₂ along e₂, N, applied at (A, B),
/// m, from the structure CG along (e₁, e₂), with a pure moment C about e₃ = e₁ × e₂, N m.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Item {
    pub f1: f64,
    pub f2: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

/// A structure point: its body, the load station bucket its forces fall into, its arm d = X_cg − X
/// (m) and the rows of its deflection w and slope w′ over the kept modes (φ and φ′ at the point).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PointRows {
    pub body: usize,
    pub bucket: usize,
    pub arm: f64,
    pub w: Vec<f64>,
    pub slope: Vec<f64>,
}

/// A mass of the structure as the load recovery integrates it: a Gauss point of the distributed
/// mass, or a concentrated mass at its station.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MassItem {
    pub point: PointRows,
    /// Mass, kg (Gauss weight × length × mass per length for a Gauss point).
    pub mass: f64,
    /// Pitch inertia about its own centre, kg m².
    pub inertia: f64,
}

/// A load station with the rows its loads need.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StationData {
    pub body: usize,
    /// Body station, m.
    pub x: f64,
    pub arm: f64,
    /// Row of its deflection w over the kept modes.
    pub w: Vec<f64>,
    /// Mode-displacement rows over η: −EI φᵢ″ (N m per √kg m) and −(EI φᵢ″)′ (N per √kg m); `None`
    /// on a body that does not bend.
    pub moment_modal: Option<Vec<f64>>,
    pub shear_modal: Option<Vec<f64>>,
    /// Shell radius, m.
    pub radius: Option<f64>,
}

/// A connection as the load recovery sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LinkData {
    pub name: String,
    pub kind: ConnectionKind,
    pub booster: usize,
    /// Buckets of its booster point and its core point.
    pub booster_bucket: usize,
    pub core_bucket: usize,
    /// Arm of the core point, m; the pair of connection forces acts at the core point.
    pub arm: f64,
    /// Row over the kept modes of the core point's deflection (B = w_c).
    pub core_w: Vec<f64>,
    /// Rows over the kept modes of Δ = w_booster − w_core and Δ′.
    pub relative_w: Vec<f64>,
    pub relative_slope: Vec<f64>,
    /// Lateral stiffness and damping of an elastic connection of the multi-beam model (0 otherwise).
    pub stiffness: f64,
    pub damping: f64,
    /// Rotational stiffness carried by the multi-beam model (0 otherwise), N m/rad.
    pub rotational_stiffness: f64,
    /// Whether this is its booster's forward-most connection, which carries the booster's axial load.
    pub carries_axial: bool,
}

/// One booster's connection-force solve: unknowns u = (P_j lateral forces on the booster, then C_j
/// moments of its rotational connections); u = u₀ + K (b − A u₀) with A the 2 × n balance rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BoosterBalance {
    pub body: usize,
    pub links: Vec<usize>,
    /// Links whose moment is an unknown.
    pub moment_links: Vec<usize>,
    /// Balance rows, 2 × n row-major: lateral force, moment about the structure CG.
    pub rows: Vec<f64>,
    /// K = W Aᵀ (A W Aᵀ)⁻¹, n × 2 row-major.
    pub gain: Vec<f64>,
}

/// Everything the load recovery precomputes from the vehicle and the coupled model.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadModel {
    /// The structure's masses, as moments per bucket.
    pub(crate) moments: MassMoments,
    pub(crate) stations: Vec<StationData>,
    /// Index of every body's first station in `stations`, and one past the last body's.
    pub(crate) first_station: Vec<usize>,
    pub(crate) links: Vec<LinkData>,
    pub(crate) balances: Vec<BoosterBalance>,
    /// Rows of the slosh masses' and engines' structure points and of every aerodynamic point, in
    /// the model's order.
    pub(crate) slosh: Vec<PointRows>,
    pub(crate) engines: Vec<PointRows>,
    pub(crate) aero: Vec<PointRows>,
    /// The aerodynamic points' normal-force slopes as moments per bucket (the linear model's).
    pub(crate) aero_moments: AeroMoments,
    pub(crate) body_names: Vec<String>,
    /// Bucket of the drag (the structure CG on the core).
    pub(crate) drag_bucket: usize,
    /// Body lengths, m.
    pub(crate) lengths: Vec<f64>,
}

/// Loads of one sample, flat in station and link order.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SampleLoads {
    pub axial: Vec<f64>,
    pub shear: Vec<f64>,
    pub moment: Vec<f64>,
    pub link_lateral: Vec<f64>,
    pub link_moment: Vec<f64>,
    pub link_axial: Vec<f64>,
    /// k Δ + c Δ̇ of every connection (0 for a rigid one), N.
    pub link_lateral_modal: Vec<f64>,
}

impl SampleLoads {
    /// Zero loads, sized for the stations and links of `lm`.
    pub fn new(lm: &LoadModel) -> SampleLoads {
        let (n_s, n_l) = (lm.stations.len(), lm.links.len());
        SampleLoads {
            axial: vec![0.0; n_s],
            shear: vec![0.0; n_s],
            moment: vec![0.0; n_s],
            link_lateral: vec![0.0; n_l],
            link_moment: vec![0.0; n_l],
            link_axial: vec![0.0; n_l],
            link_lateral_modal: vec![0.0; n_l],
        }
    }
}

/// The histories of every quantity of [`SampleLoads`] (outer index: station or link; inner: sample),
/// with the mode-displacement shear and moment of every station (`None` on a body that does not bend).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct LoadSeries {
    pub axial: Vec<Vec<f64>>,
    pub shear: Vec<Vec<f64>>,
    pub moment: Vec<Vec<f64>>,
    pub shear_modal: Vec<Option<Vec<f64>>>,
    pub moment_modal: Vec<Option<Vec<f64>>>,
    pub link_lateral: Vec<Vec<f64>>,
    pub link_moment: Vec<Vec<f64>>,
    pub link_axial: Vec<Vec<f64>>,
    pub link_lateral_modal: Vec<Vec<f64>>,
}

/// Σ F₁, Σ F₂ and Σ (A F₂ − B F₁ + C) (the moment about the structure CG) of a set of items.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Totals {
    f1: f64,
    f2: f64,
    moment: f64,
}

impl Totals {
    fn add(&mut self, i: &Item) {
        self.f1 += i.f1;
        self.f2 += i.f2;
        self.moment += i.a * i.f2 - i.b * i.f1 + i.c;
    }
    fn merge(&mut self, o: &Totals) {
        self.f1 += o.f1;
        self.f2 += o.f2;
        self.moment += o.moment;
    }
}

/// The items of one sample, summed per bucket: a bucket is a load station, and holds the forces on
/// the part of its body between the station before it and itself (the tail's holds the rest).
#[derive(Debug, Clone, Default)]
pub(crate) struct Buckets(Vec<Totals>);

impl Buckets {
    /// One bucket per station, then one per body for the forces aft of its last station when that
    /// is not the tail (they count in the body's balance, in no station's loads).
    pub fn new(lm: &LoadModel) -> Buckets {
        Buckets(vec![
            Totals::default();
            lm.stations.len() + lm.lengths.len()
        ])
    }
    /// Empties every bucket for the next sample.
    pub fn reset(&mut self) {
        self.0.fill(Totals::default());
    }
    pub fn add(&mut self, bucket: usize, item: &Item) {
        self.0[bucket].add(item);
    }
    /// A force (F₁, F₂), N, and pure moment C, N m, at structure point `p` deflected by `w`, m.
    pub fn add_at(&mut self, p: &PointRows, [f1, f2]: [f64; 2], w: f64, c: f64) {
        let item = Item {
            f1,
            f2,
            a: p.arm,
            b: w,
            c,
        };
        self.add(p.bucket, &item);
    }
    /// The axial drag −D e₁ at the structure CG, where the equations apply it.
    pub fn add_drag(&mut self, lm: &LoadModel, drag: f64) {
        self.add(
            lm.drag_bucket,
            &Item {
                f1: -drag,
                ..Item::default()
            },
        );
    }
}

/// The structure's masses ([`MassItem`]s: Gauss points and concentrated masses) summed per bucket as
/// moments over the kept modes, so that a sample's inertia forces are a few short products per bucket
/// instead of a sum over every mass (docs/loads.md §8). With mᵢ, dᵢ, Jᵢ, φᵢ, φ′ᵢ the mass, arm, pitch
/// inertia and the deflection and slope rows of mass i, per bucket: m₀ = Σ m, m₁ = Σ m d,
/// m₂ = Σ m d², j₀ = Σ J, and over the modes s₀ = Σ m φ, s₁ = Σ m d φ, s_J = Σ J φ′ and
/// G = Σ m φ φᵀ (for the products w ẇ, w² of the nonlinear model).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MassMoments {
    n_modes: usize,
    /// Per bucket: m₀ (kg), m₁ (kg m), m₂ (kg m²), j₀ (kg m²).
    mass: Vec<f64>,
    first: Vec<f64>,
    second: Vec<f64>,
    inertia: Vec<f64>,
    /// By mode i: mode i's entry of s₀ of every bucket, then of s₁, then of s_J (3 `padded` each,
    /// the buckets padded with zeros to whole [`LANES`]), so a sample's sums run over lanes of
    /// neighbouring buckets.
    rows: Vec<f64>,
    /// By pair of modes i ≤ j ([`mode_pair`]): G_ij of every bucket (`padded` each).
    gram: Vec<f64>,
    /// The number of buckets rounded up to whole [`LANES`].
    padded: usize,
}

/// Buckets summed side by side in [`MassMoments::add_to`]: one 256-bit vector of f64.
const LANES: usize = 4;

/// Index of the pair of modes i ≤ j of n in the upper triangle, row by row.
fn mode_pair(i: usize, j: usize, n: usize) -> usize {
    i * n - i * (i + 1) / 2 + j
}

/// The motion the inertia forces of the structure's masses need: the specific force g − R of the
/// rigid motion in body axes (gravity less the structure CG's acceleration, m/s²), the pitch rate ω
/// (rad/s) and acceleration α (rad/s²), and η, η̇, η̈ of the kept modes. A mass at (d, w) with
/// w = φ·η then carries m (g − r̈) with r̈₁ = R₁ − 2ω ẇ − α w − ω² d, r̈₂ = R₂ + ẅ + α d − ω² w, at
/// (A, B) = (d, w), and the moment −J (α − φ′·η̈).
pub(crate) struct MassMotion<'a> {
    pub specific: [f64; 2],
    pub rate: f64,
    pub rate_accel: f64,
    pub eta: [&'a [f64]; 3],
    /// Whether the products of perturbations α w (in r̈₁ and its moment w f₁) are kept: true for the
    /// nonlinear model, false for the linear one, which drops them.
    pub products: bool,
}

/// The modal sums of [`LANES`] neighbouring buckets at one sample.
#[derive(Default)]
struct LaneSums {
    /// s₀·η, s₀·η̇, s₀·η̈, s₁·η, s₁·η̈, s_J·η̈.
    rows: [[f64; LANES]; 6],
    /// ηᵀ G η̇ and ηᵀ G η.
    products: [[f64; LANES]; 2],
}

impl MassMoments {
    /// The moments of `items`, each in its point's bucket, over `n_buckets` buckets.
    fn of(cm: &CoupledModel, items: &[MassItem], n_buckets: usize) -> MassMoments {
        let n = cm.n_modes();
        let padded = n_buckets.div_ceil(LANES) * LANES;
        let mut m = MassMoments {
            n_modes: n,
            mass: vec![0.0; n_buckets],
            first: vec![0.0; n_buckets],
            second: vec![0.0; n_buckets],
            inertia: vec![0.0; n_buckets],
            rows: vec![0.0; 3 * padded * n],
            gram: vec![0.0; padded * n * (n + 1) / 2],
            padded,
        };
        for item in items {
            let (b, p, mass) = (item.point.bucket, &item.point, item.mass);
            m.mass[b] += mass;
            m.first[b] += mass * p.arm;
            m.second[b] += mass * p.arm * p.arm;
            m.inertia[b] += item.inertia;
            for (i, &phi) in p.w.iter().enumerate() {
                let at = i * 3 * padded + b;
                m.rows[at] += mass * phi;
                m.rows[at + padded] += mass * p.arm * phi;
                m.rows[at + 2 * padded] += item.inertia * p.slope[i];
                for (j, &phj) in p.w.iter().enumerate().skip(i) {
                    m.gram[mode_pair(i, j, n) * padded + b] += mass * phi * phj;
                }
            }
        }
        m
    }

    /// The modal sums of the buckets `lane0..lane0 + LANES`, each summed mode by mode (pair by pair
    /// for G) in mode order, [`LANES`] buckets side by side; `pairs` holds the coefficients of G's
    /// upper triangle in ηᵀ G η̇ and ηᵀ G η (empty without the products).
    fn lane_sums(&self, lane0: usize, eta: [&[f64]; 3], pairs: &[[f64; 2]]) -> LaneSums {
        let padded = self.padded;
        let mut s = LaneSums::default();
        for (i, column) in self.rows.chunks_exact(3 * padded).enumerate() {
            let (x0, x1, x2) = (eta[0][i], eta[1][i], eta[2][i]);
            let lanes = |k: usize| -> &[f64; LANES] {
                column[k * padded + lane0..][..LANES]
                    .try_into()
                    .expect("LANES entries")
            };
            let (r0, r1, r_j) = (lanes(0), lanes(1), lanes(2));
            for l in 0..LANES {
                s.rows[0][l] += x0 * r0[l];
                s.rows[1][l] += x1 * r0[l];
                s.rows[2][l] += x2 * r0[l];
                s.rows[3][l] += x0 * r1[l];
                s.rows[4][l] += x2 * r1[l];
                s.rows[5][l] += x2 * r_j[l];
            }
        }
        for (&[rate, square], column) in pairs.iter().zip(self.gram.chunks_exact(padded)) {
            let g: &[f64; LANES] = column[lane0..][..LANES].try_into().expect("LANES entries");
            let [rate_sums, square_sums] = &mut s.products;
            for ((a, b), &gl) in rate_sums.iter_mut().zip(square_sums.iter_mut()).zip(g) {
                *a += rate * gl;
                *b += square * gl;
            }
        }
        s
    }

    /// Adds every bucket's inertia (and, with gravity in `specific`, weight) forces at `motion`. The
    /// modal sums of [`LANES`] neighbouring buckets are built side by side, each bucket's in the
    /// order of the modes (pairs of modes for G), as the item-by-item sums reassociated.
    pub fn add_to(&self, buckets: &mut Buckets, motion: &MassMotion) {
        let (n, n_b) = (self.n_modes, self.mass.len());
        let [eta, eta_rate, _] = motion.eta;
        // The coefficients of G_ij (i ≤ j) in ηᵀ G η̇ and ηᵀ G η.
        let mut pairs: Vec<[f64; 2]> = Vec::with_capacity(n * (n + 1) / 2);
        if motion.products {
            for i in 0..n {
                pairs.push([eta[i] * eta_rate[i], eta[i] * eta[i]]);
                for j in i + 1..n {
                    pairs.push([
                        eta[i] * eta_rate[j] + eta[j] * eta_rate[i],
                        2.0 * eta[i] * eta[j],
                    ]);
                }
            }
        }
        let [g1, g2] = motion.specific;
        let (w, alpha) = (motion.rate, motion.rate_accel);
        for lane0 in (0..n_b).step_by(LANES) {
            let s = self.lane_sums(lane0, motion.eta, &pairs);
            for (l, b) in (lane0..n_b.min(lane0 + LANES)).enumerate() {
                let [w_sum, w_rate_sum, w_accel_sum, arm_w_sum, arm_w_accel_sum, inertia_slope_accel] =
                    s.rows.map(|r| r[l]);
                let [w_w_rate, w_w] = s.products.map(|r| r[l]);
                let (m0, m1, m2) = (self.mass[b], self.first[b], self.second[b]);
                let alpha_w = if motion.products { alpha * w_sum } else { 0.0 };
                let f1 = g1 * m0 + 2.0 * w * w_rate_sum + alpha_w + w * w * m1;
                let f2 = g2 * m0 - w_accel_sum - alpha * m1 + w * w * w_sum;
                let arm_f2 = g2 * m1 - arm_w_accel_sum - alpha * m2 + w * w * arm_w_sum;
                let w_f1 = g1 * w_sum + 2.0 * w * w_w_rate + alpha * w_w + w * w * arm_w_sum;
                let c = -alpha * self.inertia[b] + inertia_slope_accel;
                let totals = &mut buckets.0[b];
                totals.f1 += f1;
                totals.f2 += f2;
                totals.moment += arm_f2 - w_f1 + c;
            }
        }
    }
}

/// A row over the global DOFs as a row over the kept modes: its value in each mode shape.
fn modal_row(cm: &CoupledModel, row: &DofRow) -> Vec<f64> {
    cm.basis().modes[..cm.n_modes()]
        .iter()
        .map(|m| eval_row(row, &m.shape))
        .collect()
}

/// Bending loads of one plane at one station.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneLoads {
    /// Shear V, N: the force along the plane's lateral axis (e₂ for pitch) that the aft part exerts on
    /// the part forward of the station, by force summation, one per sample.
    pub shear: Vec<f64>,
    /// Bending moment M, N m, about the plane's normal (e₃ = e₁ × e₂ for pitch) that the aft part
    /// exerts on the forward part, about the deformed section centre, by force summation.
    pub moment: Vec<f64>,
    /// The mode-displacement form −(EI w″)′, N (`None` on a body that does not bend).
    pub shear_modal: Option<Vec<f64>>,
    /// The mode-displacement form −EI w″, N m.
    pub moment_modal: Option<Vec<f64>>,
}

/// Loads at one station of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionLoads {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body name.
    pub body_name: String,
    /// Body station, m from the body's nose.
    pub x: f64,
    /// Shell radius, m, when the vehicle file gives one.
    pub radius: Option<f64>,
    /// Axial load N, N, compression positive: the force along e₁ that the aft part exerts on the
    /// forward part.
    pub axial: Vec<f64>,
    /// Bending loads, one per plane of [`PLANES`].
    pub planes: Vec<PlaneLoads>,
}

impl SectionLoads {
    /// Equivalent axial line load N_eq = N/(2πR) + |M|/(πR²), N/m (compression positive, the most
    /// compressed fibre; |M| the resultant over the planes), one per sample; `None` without a radius.
    pub fn line_load(&self) -> Option<Vec<f64>> {
        let r = self.radius?;
        Some(
            (0..self.axial.len())
                .map(|k| {
                    let moment = self
                        .planes
                        .iter()
                        .map(|p| p.moment[k] * p.moment[k])
                        .sum::<f64>()
                        .sqrt();
                    line_load(self.axial[k], moment, r)
                })
                .collect(),
        )
    }
}

/// Equivalent axial line load of a thin cylindrical shell of radius `radius` (m) under axial load
/// `axial` (N, compression positive) and bending moment magnitude `moment` (N m): N/(2πR) + |M|/(πR²),
/// N/m of circumference, at the most compressed fibre.
pub fn line_load(axial: f64, moment: f64, radius: f64) -> f64 {
    use std::f64::consts::PI;
    axial / (2.0 * PI * radius) + moment.abs() / (PI * radius * radius)
}

/// Loads in one plane of one connection.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneConnectionLoads {
    /// Lateral force the booster exerts on the core, N, by force summation (the booster's balance).
    pub force: Vec<f64>,
    /// The mode-displacement form k Δ + c Δ̇ of an elastic connection, N (`None` for a rigid one,
    /// whose force is a constraint force).
    pub force_modal: Option<Vec<f64>>,
    /// Moment the booster exerts on the core through a rotational spring, N m (zeros without one).
    pub moment: Vec<f64>,
}

/// Loads of one connection.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionLoads {
    /// Connection name.
    pub name: String,
    /// Rigid or elastic, after any override.
    pub kind: ConnectionKind,
    /// Booster body index.
    pub booster: usize,
    /// Axial force the booster exerts on the core along e₁ (toward the nose), N; the forward-most
    /// connection of each booster carries it, the others none.
    pub axial: Vec<f64>,
    /// Per plane of [`PLANES`].
    pub planes: Vec<PlaneConnectionLoads>,
}

/// Load histories of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadHistory {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Every load station, body by body, nose to tail.
    pub sections: Vec<SectionLoads>,
    /// Every connection, in file order.
    pub connections: Vec<ConnectionLoads>,
}

/// The smallest and largest value of a history and when they happen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Minimum.
    pub min: f64,
    /// Time of the minimum, s.
    pub t_min: f64,
    /// Maximum.
    pub max: f64,
    /// Time of the maximum, s.
    pub t_max: f64,
}

impl Extremes {
    /// Extremes of `values` sampled at `t` (the first sample of a tie; NaN values are passed over).
    pub fn of(t: &[f64], values: &[f64]) -> Extremes {
        let values = &values[..values.len().min(t.len())];
        let (min, max) = value_range(values);
        // The first sample holding each extreme; none when no value is below +∞ (above −∞).
        let first =
            |v: f64, found: bool| found.then(|| values.iter().position(|&x| x == v)).flatten();
        let (i_min, i_max) = (
            first(min, min < f64::INFINITY),
            first(max, max > f64::NEG_INFINITY),
        );
        Extremes {
            min: i_min.map_or(f64::INFINITY, |i| values[i]),
            t_min: i_min.map_or(f64::NAN, |i| t[i]),
            max: i_max.map_or(f64::NEG_INFINITY, |i| values[i]),
            t_max: i_max.map_or(f64::NAN, |i| t[i]),
        }
    }
}

/// The smallest and largest of `values` (NaN passed over; +∞ and −∞ when there is none), taken
/// [`LANES`] at a time so that the comparisons vectorize.
fn value_range(values: &[f64]) -> (f64, f64) {
    let mut lo = [f64::INFINITY; LANES];
    let mut hi = [f64::NEG_INFINITY; LANES];
    let chunks = values.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for l in 0..LANES {
            lo[l] = if chunk[l] < lo[l] { chunk[l] } else { lo[l] };
            hi[l] = if chunk[l] > hi[l] { chunk[l] } else { hi[l] };
        }
    }
    let below = |a: f64, b: f64| if b < a { b } else { a };
    let above = |a: f64, b: f64| if b > a { b } else { a };
    (
        lo.into_iter()
            .chain(rest.iter().copied())
            .fold(f64::INFINITY, below),
        hi.into_iter()
            .chain(rest.iter().copied())
            .fold(f64::NEG_INFINITY, above),
    )
}

/// The envelope of one station over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeRow {
    /// Body index in `Vehicle::bodies`.
    pub body: usize,
    /// Body name.
    pub body_name: String,
    /// Body station, m.
    pub x: f64,
    /// Shear extremes, N, per plane of [`PLANES`].
    pub shear: Vec<Extremes>,
    /// Bending moment extremes, N m, per plane of [`PLANES`].
    pub moment: Vec<Extremes>,
    /// Axial load extremes, N (compression positive).
    pub axial: Extremes,
    /// Equivalent axial line load extremes, N/m, when the body has a radius.
    pub line_load: Option<Extremes>,
}

impl LoadHistory {
    /// The envelope of every station: one row per body and station.
    pub fn envelope(&self) -> Vec<EnvelopeRow> {
        self.sections
            .iter()
            .map(|s| EnvelopeRow {
                body: s.body,
                body_name: s.body_name.clone(),
                x: s.x,
                shear: s
                    .planes
                    .iter()
                    .map(|p| Extremes::of(&self.t, &p.shear))
                    .collect(),
                moment: s
                    .planes
                    .iter()
                    .map(|p| Extremes::of(&self.t, &p.moment))
                    .collect(),
                axial: Extremes::of(&self.t, &s.axial),
                line_load: s.line_load().map(|n| Extremes::of(&self.t, &n)),
            })
            .collect()
    }

    /// The sections of body `body`, nose to tail.
    pub fn body_sections(&self, body: usize) -> impl Iterator<Item = &SectionLoads> + '_ {
        self.sections.iter().filter(move |s| s.body == body)
    }
}

/// The load model: stations, the structure's masses as Gauss points and node masses, and every
/// connection's force solve.
pub fn load_model(
    vehicle: &Vehicle,
    cm: &CoupledModel,
    stations: &LoadStations,
) -> Result<LoadModel, DynamicsError> {
    let station_lists = station_lists(cm, stations)?;
    let mut first_station = vec![0];
    for list in &station_lists {
        first_station.push(first_station.last().expect("starts at 0") + list.len());
    }
    let stations: Vec<StationData> = station_lists
        .iter()
        .enumerate()
        .flat_map(|(b, list)| list.iter().map(move |&x| (b, x)))
        .map(|(b, x)| station_data(vehicle, cm, b, x))
        .collect();
    let n_buckets = stations.len() + cm.beam().bodies.len();
    let mut lm = LoadModel {
        moments: MassMoments::of(cm, &[], n_buckets),
        stations,
        first_station,
        links: Vec::new(),
        balances: Vec::new(),
        slosh: Vec::new(),
        engines: Vec::new(),
        aero: Vec::new(),
        aero_moments: AeroMoments::default(),
        body_names: cm.body_names().to_vec(),
        drag_bucket: 0,
        lengths: cm
            .beam()
            .bodies
            .iter()
            .map(|m| *m.nodes.last().expect("a mesh has nodes"))
            .collect(),
    };
    let masses: Vec<MassItem> = (0..station_lists.len())
        .flat_map(|b| mass_items(cm, &lm, b, &station_lists[b]))
        .collect();
    lm.moments = MassMoments::of(cm, &masses, n_buckets);
    let at = |p: &crate::model::ModalPoint| {
        lm.point_rows(cm, p.body, p.core_x - cm.noses()[p.body].core_x)
    };
    let slosh = cm.slosh().iter().map(|s| at(&s.point)).collect();
    let engines = cm.engines().iter().map(|e| at(&e.point)).collect();
    let aero = cm.aero().iter().map(|a| at(&a.point)).collect();
    (lm.slosh, lm.engines, lm.aero) = (slosh, engines, aero);
    lm.aero_moments = AeroMoments::of(cm, &lm.aero, n_buckets);
    lm.drag_bucket = lm.bucket(0, cm.structure_cg_x() - cm.noses()[0].core_x);
    lm.links = link_data(cm, &lm);
    lm.balances = booster_balances(vehicle, cm, &lm.links)?;
    Ok(lm)
}

fn station_lists(
    cm: &CoupledModel,
    stations: &LoadStations,
) -> Result<Vec<Vec<f64>>, DynamicsError> {
    let lengths: Vec<f64> = cm
        .beam()
        .bodies
        .iter()
        .map(|m| *m.nodes.last().expect("a mesh has nodes"))
        .collect();
    match stations {
        LoadStations::Nodes(n) => {
            if *n < 2 {
                return Err(DynamicsError::OptionOutOfRange {
                    quantity: "load stations per body",
                    value: *n as f64,
                    allowed: "at least 2 (nose and tail)".into(),
                });
            }
            Ok(cm
                .beam()
                .bodies
                .iter()
                .map(|m| thinned(&m.nodes, *n))
                .collect())
        }
        LoadStations::Given(lists) => {
            if lists.len() != lengths.len() {
                return Err(DynamicsError::OptionOutOfRange {
                    quantity: "load station lists",
                    value: lists.len() as f64,
                    allowed: format!("one per body ({})", lengths.len()),
                });
            }
            lists
                .iter()
                .zip(&lengths)
                .map(|(list, &length)| {
                    let mut list = list.clone();
                    if let Some(&bad) = list
                        .iter()
                        .find(|x| !(x.is_finite() && (0.0..=length).contains(*x)))
                    {
                        return Err(DynamicsError::OptionOutOfRange {
                            quantity: "load station",
                            value: bad,
                            allowed: format!("[0, {length}] m (the body)"),
                        });
                    }
                    list.sort_by(f64::total_cmp);
                    list.dedup();
                    if list.is_empty() {
                        return Err(DynamicsError::OptionOutOfRange {
                            quantity: "load stations of a body",
                            value: 0.0,
                            allowed: "at least one".into(),
                        });
                    }
                    Ok(list)
                })
                .collect()
        }
    }
}

/// At most `n` of `nodes`, evenly spaced in index, first and last included.
fn thinned(nodes: &[f64], n: usize) -> Vec<f64> {
    let last = nodes.len() - 1;
    if nodes.len() <= n {
        return nodes.to_vec();
    }
    let mut picked: Vec<f64> = (0..n)
        .map(|k| nodes[((k * last) as f64 / (n - 1) as f64).round() as usize])
        .collect();
    picked.dedup();
    picked
}

/// The structure's masses on body `b`: 4 Gauss points on every piece of every element (the elements
/// split at the load stations, so each station cuts between points), which integrate the inertia of
/// the linear mass per length times the cubic deflection (and its square, degree 7) exactly; and
/// the concentrated masses at their stations.
fn mass_items(cm: &CoupledModel, lm: &LoadModel, b: usize, stations: &[f64]) -> Vec<MassItem> {
    let mesh = &cm.beam().bodies[b];
    let mut items = Vec::new();
    for (e, &[m1, m2]) in mesh.mass_per_length.iter().enumerate() {
        let (x1, x2) = (mesh.nodes[e], mesh.nodes[e + 1]);
        let mut cuts = vec![x1];
        cuts.extend(stations.iter().copied().filter(|&x| x > x1 && x < x2));
        cuts.push(x2);
        for w in cuts.windows(2) {
            let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            for &(xi, weight) in &GAUSS_4 {
                let x = mid + half * xi;
                let m = m1 + (m2 - m1) * (x - x1) / (x2 - x1);
                items.push(MassItem {
                    point: lm.point_rows(cm, b, x),
                    mass: weight * half * m,
                    inertia: 0.0,
                });
            }
        }
    }
    for c in &mesh.concentrated {
        items.push(MassItem {
            point: lm.point_rows(cm, b, c.station),
            mass: c.mass,
            inertia: c.pitch_inertia,
        });
    }
    items
}

/// The modal values of a row of local Hermite coefficients on the element holding `x`.
fn element_row(
    cm: &CoupledModel,
    b: usize,
    x: f64,
    coefficients: impl Fn(f64, f64) -> [f64; 4],
) -> Vec<f64> {
    let mesh = &cm.beam().bodies[b];
    let n = mesh.nodes.len();
    let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, n - 1) - 1;
    let h = mesh.nodes[e + 1] - mesh.nodes[e];
    let xi = ((x - mesh.nodes[e]) / h).clamp(0.0, 1.0);
    let coef = coefficients(xi, h);
    let local = [
        &mesh.dofs[e][0],
        &mesh.dofs[e][1],
        &mesh.dofs[e + 1][0],
        &mesh.dofs[e + 1][1],
    ];
    let row: DofRow = local
        .iter()
        .zip(coef)
        .flat_map(|(r, c)| r.iter().map(move |&(d, v)| (d, c * v)))
        .collect();
    cm.basis().modes[..cm.n_modes()]
        .iter()
        .map(|m| eval_row(&row, &m.shape))
        .collect()
}

fn station_data(vehicle: &Vehicle, cm: &CoupledModel, b: usize, x: f64) -> StationData {
    let body = &vehicle.bodies[b];
    let modal = cm.beam().bodies[b].elastic.then(|| {
        let mesh = &cm.beam().bodies[b];
        let n = mesh.nodes.len();
        let e = mesh.nodes.partition_point(|&xn| xn <= x).clamp(1, n - 1) - 1;
        let (x1, x2) = (mesh.nodes[e], mesh.nodes[e + 1]);
        let ei1 = body.section_at(x1).1.bending_stiffness;
        let ei2 = body.section_at(x2).0.bending_stiffness;
        let ei_x = ei1 + (ei2 - ei1) * ((x - x1) / (x2 - x1)).clamp(0.0, 1.0);
        let ei_slope = (ei2 - ei1) / (x2 - x1);
        let curvature = element_row(cm, b, x, element::shape_curvature);
        let third = element_row(cm, b, x, |_, h| element::shape_curvature_slope(h));
        let moment: Vec<f64> = curvature.iter().map(|c| -ei_x * c).collect();
        let shear: Vec<f64> = curvature
            .iter()
            .zip(&third)
            .map(|(c, t)| -(ei_slope * c + ei_x * t))
            .collect();
        (moment, shear)
    });
    let (moment_modal, shear_modal) = match modal {
        Some((m, v)) => (Some(m), Some(v)),
        None => (None, None),
    };
    StationData {
        body: b,
        x,
        arm: cm.structure_cg_x() - (cm.noses()[b].core_x + x),
        w: modal_row(cm, &cm.beam().point_rows(b, x).0),
        moment_modal,
        shear_modal,
        radius: body.radius_at(x),
    }
}

fn link_data(cm: &CoupledModel, lm: &LoadModel) -> Vec<LinkData> {
    let multi = cm.beam().kind == BeamModelKind::Multi;
    let links = &cm.beam().connections;
    links
        .iter()
        .map(|l| {
            let (core_w, core_slope) = cm.beam().point_rows(0, l.core_x);
            let (booster_w, booster_slope) = cm.beam().point_rows(l.booster, l.booster_x);
            let forward_most = links
                .iter()
                .filter(|o| o.booster == l.booster)
                .map(|o| o.booster_x)
                .fold(f64::INFINITY, f64::min);
            let elastic = multi && l.kind == ConnectionKind::Elastic;
            let damping = if cm.options().damping {
                l.lateral_damping
            } else {
                0.0
            };
            LinkData {
                name: l.name.clone(),
                kind: l.kind,
                booster: l.booster,
                booster_bucket: lm.bucket(l.booster, l.booster_x),
                core_bucket: lm.bucket(0, l.core_x - cm.noses()[0].core_x),
                arm: cm.structure_cg_x() - l.core_x,
                relative_w: modal_row(cm, &difference(&booster_w, &core_w)),
                relative_slope: modal_row(cm, &difference(&booster_slope, &core_slope)),
                core_w: modal_row(cm, &core_w),
                stiffness: if elastic { l.lateral_stiffness } else { 0.0 },
                damping: if elastic { damping } else { 0.0 },
                rotational_stiffness: if multi { l.rotational_stiffness } else { 0.0 },
                carries_axial: l.booster_x == forward_most,
            }
        })
        .collect()
}

/// Per booster: its two balance equations (lateral force, moment about the structure CG) over the
/// unknown connection forces, and the gain of the smallest correction (moments weighted by the
/// booster length squared, so forces and moments compare) that makes the mode-displacement estimates
/// balance. With two lateral connections at different stations the balance alone decides the forces.
fn booster_balances(
    vehicle: &Vehicle,
    cm: &CoupledModel,
    links: &[LinkData],
) -> Result<Vec<BoosterBalance>, DynamicsError> {
    (1..cm.body_names().len())
        .map(|b| {
            let mine: Vec<usize> = (0..links.len())
                .filter(|&j| links[j].booster == b)
                .collect();
            let moment_links: Vec<usize> = mine
                .iter()
                .copied()
                .filter(|&j| links[j].rotational_stiffness > 0.0)
                .collect();
            let n = mine.len() + moment_links.len();
            let mut rows = vec![0.0; 2 * n];
            for (k, &j) in mine.iter().enumerate() {
                rows[k] = 1.0;
                rows[n + k] = links[j].arm;
            }
            for k in 0..moment_links.len() {
                rows[n + mine.len() + k] = 1.0;
            }
            let length = vehicle.bodies[b].length;
            let weight: Vec<f64> = (0..n)
                .map(|k| if k < mine.len() { 1.0 } else { length * length })
                .collect();
            // A W Aᵀ (2 × 2) and its inverse.
            let s = |r: usize, c: usize| -> f64 {
                (0..n)
                    .map(|k| rows[r * n + k] * weight[k] * rows[c * n + k])
                    .sum()
            };
            let (s00, s01, s11) = (s(0, 0), s(0, 1), s(1, 1));
            let det = s00 * s11 - s01 * s01;
            if n == 0 || det.abs() <= 1e-12 * (s00 * s11).abs() {
                return Err(DynamicsError::ConnectionLoadsUndetermined {
                    booster: cm.body_names()[b].clone(),
                });
            }
            let inv = [s11 / det, -s01 / det, -s01 / det, s00 / det];
            let gain = (0..n)
                .flat_map(|k| {
                    let (a0, a1) = (rows[k] * weight[k], rows[n + k] * weight[k]);
                    [a0 * inv[0] + a1 * inv[2], a0 * inv[1] + a1 * inv[3]]
                })
                .collect();
            Ok(BoosterBalance {
                body: b,
                links: mine,
                moment_links,
                rows,
                gain,
            })
        })
        .collect()
}

impl LoadModel {
    /// Number of load stations over all bodies.
    pub fn n_stations(&self) -> usize {
        self.stations.len()
    }

    /// Number of connections.
    pub fn n_connections(&self) -> usize {
        self.links.len()
    }

    /// (body, body station m) of every load station, in output order.
    pub fn stations(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.stations.iter().map(|s| (s.body, s.x))
    }

    /// The bucket of a force at body station `x` of body `b`: the first station aft of it (a force
    /// at a station is just aft of the station's cut); aft of the last station, the tail's if that is
    /// the last station, else the body's overflow bucket.
    pub(crate) fn bucket(&self, b: usize, x: f64) -> usize {
        let (first, end) = (self.first_station[b], self.first_station[b + 1]);
        let stations = &self.stations[first..end];
        let tol = 1e-9 * self.lengths[b].max(1.0);
        let k = stations.partition_point(|st| st.x <= x + tol);
        if k < stations.len() {
            first + k
        } else if stations[stations.len() - 1].x >= self.lengths[b] - tol {
            end - 1
        } else {
            self.stations.len() + b
        }
    }

    /// The rows of a structure point at body station `x` of body `b`.
    pub(crate) fn point_rows(&self, cm: &CoupledModel, b: usize, x: f64) -> PointRows {
        let (w, slope) = cm.beam().point_rows(b, x);
        PointRows {
            body: b,
            bucket: self.bucket(b, x),
            arm: cm.structure_cg_x() - (cm.noses()[b].core_x + x),
            w: modal_row(cm, &w),
            slope: modal_row(cm, &slope),
        }
    }

    /// Every booster's connection forces from its balance and the mode-displacement estimates
    /// (k Δ + c Δ̇ on the core, N; the rotational spring's k_r Δw′ on the booster, N m), added to the
    /// buckets of the booster and of the core.
    fn add_connections(&self, buckets: &mut Buckets, eta: &[f64], out: &mut SampleLoads) {
        for bal in &self.balances {
            let mut totals = buckets.0[self.stations.len() + bal.body];
            let (first, end) = (
                self.first_station[bal.body],
                self.first_station[bal.body + 1],
            );
            buckets.0[first..end].iter().for_each(|t| totals.merge(t));
            let axial_on_booster = -totals.f1;
            let fwd = bal
                .links
                .iter()
                .copied()
                .find(|&j| self.links[j].carries_axial);
            let axial_offset = fwd.map_or(0.0, |j| dot(&self.links[j].core_w, eta));
            let mut unknowns: Vec<f64> = bal
                .links
                .iter()
                .map(|&j| -out.link_lateral_modal[j])
                .chain(bal.moment_links.iter().map(|&j| out.link_moment[j]))
                .collect();
            let n = unknowns.len();
            let b_rhs = [-totals.f2, -totals.moment + axial_offset * axial_on_booster];
            let residual: Vec<f64> = (0..2)
                .map(|r| {
                    b_rhs[r]
                        - (0..n)
                            .map(|k| bal.rows[r * n + k] * unknowns[k])
                            .sum::<f64>()
                })
                .collect();
            for (k, x) in unknowns.iter_mut().enumerate() {
                *x += bal.gain[2 * k] * residual[0] + bal.gain[2 * k + 1] * residual[1];
            }
            for (k, &j) in bal.links.iter().enumerate() {
                let link = &self.links[j];
                let moment = bal
                    .moment_links
                    .iter()
                    .position(|&m| m == j)
                    .map_or(0.0, |m| unknowns[bal.links.len() + m]);
                let on_booster = Item {
                    f1: if Some(j) == fwd {
                        axial_on_booster
                    } else {
                        0.0
                    },
                    f2: unknowns[k],
                    a: link.arm,
                    b: dot(&link.core_w, eta),
                    c: moment,
                };
                buckets.add(link.booster_bucket, &on_booster);
                buckets.add(
                    link.core_bucket,
                    &Item {
                        f1: -on_booster.f1,
                        f2: -on_booster.f2,
                        c: -on_booster.c,
                        ..on_booster
                    },
                );
                out.link_lateral[j] = -on_booster.f2;
                out.link_moment[j] = -on_booster.c;
                out.link_axial[j] = -on_booster.f1;
            }
        }
    }

    /// The loads of one sample, into `out`, from the buckets of every body's items (connections
    /// excluded; the connections are added to `buckets`) and the modal coordinates η and rates η̇.
    pub(crate) fn finish(
        &self,
        buckets: &mut Buckets,
        eta: &[f64],
        eta_rate: &[f64],
        out: &mut SampleLoads,
    ) {
        // Mode-displacement estimates: k Δ + c Δ̇ on the core, k_r Δw′ on the booster.
        for (j, l) in self.links.iter().enumerate() {
            out.link_lateral_modal[j] =
                l.stiffness * dot(&l.relative_w, eta) + l.damping * dot(&l.relative_w, eta_rate);
            out.link_moment[j] = l.rotational_stiffness * dot(&l.relative_slope, eta);
        }
        self.add_connections(buckets, eta, out);
        for b in 0..self.first_station.len() - 1 {
            let mut running = Totals::default();
            for i in self.first_station[b]..self.first_station[b + 1] {
                let st = &self.stations[i];
                running.merge(&buckets.0[i]);
                let w = dot(&st.w, eta);
                out.axial[i] = -running.f1;
                out.shear[i] = -running.f2;
                out.moment[i] = -(running.moment - st.arm * running.f2 + w * running.f1);
            }
        }
    }

    /// Assembles a history from load series.
    pub(crate) fn history(&self, t: Vec<f64>, series: LoadSeries) -> LoadHistory {
        let LoadSeries {
            axial,
            shear,
            moment,
            shear_modal,
            moment_modal,
            link_lateral,
            link_moment,
            link_axial,
            link_lateral_modal,
        } = series;
        let sections = self
            .stations
            .iter()
            .zip(axial)
            .zip(shear.into_iter().zip(moment))
            .zip(shear_modal.into_iter().zip(moment_modal))
            .map(
                |(((st, axial), (shear, moment)), (shear_modal, moment_modal))| SectionLoads {
                    body: st.body,
                    body_name: self.body_names[st.body].clone(),
                    x: st.x,
                    radius: st.radius,
                    axial,
                    planes: vec![PlaneLoads {
                        shear,
                        moment,
                        shear_modal,
                        moment_modal,
                    }],
                },
            )
            .collect();
        let connections = self
            .links
            .iter()
            .zip(link_axial)
            .zip(link_lateral.into_iter().zip(link_moment))
            .zip(link_lateral_modal)
            .map(|(((l, axial), (force, moment)), modal)| ConnectionLoads {
                name: l.name.clone(),
                kind: l.kind,
                booster: l.booster,
                axial,
                planes: vec![PlaneConnectionLoads {
                    force,
                    force_modal: (l.stiffness > 0.0).then_some(modal),
                    moment,
                }],
            })
            .collect();
        LoadHistory {
            t,
            sections,
            connections,
        }
    }

    /// The mode-displacement shear and moment of every station over the samples of η (`eta(i, k)`:
    /// ηᵢ at sample k of `n_samples`; `None` on a body that does not bend), as one matrix product
    /// whose columns are the histories.
    #[allow(clippy::type_complexity)]
    pub(crate) fn modal_series(
        &self,
        n_samples: usize,
        eta: impl Fn(usize, usize) -> f64,
    ) -> (Vec<Option<Vec<f64>>>, Vec<Option<Vec<f64>>>) {
        let rows: Vec<&Vec<f64>> = self
            .stations
            .iter()
            .flat_map(|s| s.shear_modal.iter().chain(&s.moment_modal))
            .collect();
        let n_modes = rows.first().map_or(0, |r| r.len());
        let r_t = faer::Mat::from_fn(n_modes, rows.len(), |j, i| rows[i][j]);
        let mut histories: Vec<Vec<f64>> = (0..rows.len())
            .map(|_| Vec::with_capacity(n_samples))
            .collect();
        // Blocks of samples, so the product stays in cache and is written once, into the histories.
        const BLOCK: usize = 256;
        let mut product = faer::Mat::<f64>::zeros(BLOCK, rows.len());
        for k0 in (0..n_samples).step_by(BLOCK) {
            let cols = BLOCK.min(n_samples - k0);
            let e_t = faer::Mat::from_fn(cols, n_modes, |k, i| eta(i, k0 + k));
            faer::linalg::matmul::matmul(
                product.as_mut().subrows_mut(0, cols),
                faer::Accum::Replace,
                &e_t,
                &r_t,
                1.0,
                faer::Par::Seq,
            );
            for (i, h) in histories.iter_mut().enumerate() {
                h.extend_from_slice(&product.col_as_slice(i)[..cols]);
            }
        }
        let mut histories = histories.into_iter();
        let mut take =
            |present: bool| present.then(|| histories.next().expect("one history per modal row"));
        let mut shear = Vec::new();
        let mut moment = Vec::new();
        for s in &self.stations {
            shear.push(take(s.shear_modal.is_some()));
            moment.push(take(s.moment_modal.is_some()));
        }
        (shear, moment)
    }
}

impl LoadSeries {
    /// Empty series of `lm` with room for `n_samples` samples and the mode-displacement histories
    /// `modal` (from [`LoadModel::modal_series`]).
    #[allow(clippy::type_complexity)]
    pub(crate) fn with_capacity(
        lm: &LoadModel,
        n_samples: usize,
        modal: (Vec<Option<Vec<f64>>>, Vec<Option<Vec<f64>>>),
    ) -> LoadSeries {
        let (n_s, n_l) = (lm.stations.len(), lm.links.len());
        let histories =
            |n: usize| -> Vec<Vec<f64>> { (0..n).map(|_| Vec::with_capacity(n_samples)).collect() };
        LoadSeries {
            axial: histories(n_s),
            shear: histories(n_s),
            moment: histories(n_s),
            shear_modal: modal.0,
            moment_modal: modal.1,
            link_lateral: histories(n_l),
            link_moment: histories(n_l),
            link_axial: histories(n_l),
            link_lateral_modal: histories(n_l),
        }
    }

    /// Appends one sample's loads.
    pub(crate) fn push(&mut self, sample: &SampleLoads) {
        let push = |to: &mut [Vec<f64>], from: &[f64]| {
            to.iter_mut().zip(from).for_each(|(t, &v)| t.push(v))
        };
        push(&mut self.axial, &sample.axial);
        push(&mut self.shear, &sample.shear);
        push(&mut self.moment, &sample.moment);
        push(&mut self.link_lateral, &sample.link_lateral);
        push(&mut self.link_moment, &sample.link_moment);
        push(&mut self.link_axial, &sample.link_axial);
        push(&mut self.link_lateral_modal, &sample.link_lateral_modal);
    }
}
