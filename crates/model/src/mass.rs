//! Rigid-body mass properties of the whole vehicle with frozen liquid, integrated exactly from the
//! station tables (linear mass per length integrates in closed form).

use crate::vehicle::{Body, Tank, TankShape, Vehicle};

/// Mass properties of the vehicle in the pitch plane, liquid frozen and settled aft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass, kg.
    pub mass: f64,
    /// Centre of gravity, core station, m.
    pub cg_core_x: f64,
    /// Pitch moment of inertia about the CG, kg m² (bodies as lines on the core axis: lateral offsets of
    /// the boosters are not modelled, see docs/structure.md).
    pub pitch_inertia: f64,
}

/// Zeroth, first and second moments ∫ m dX, ∫ m X dX, ∫ m X² dX about core station 0.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    m0: f64,
    m1: f64,
    m2: f64,
}

impl Moments {
    fn add(&mut self, o: Moments) {
        self.m0 += o.m0;
        self.m1 += o.m1;
        self.m2 += o.m2;
    }

    /// A line density varying linearly from `ma` at `a` to `mb` at `b` (core stations).
    fn linear(a: f64, b: f64, ma: f64, mb: f64) -> Moments {
        // Simpson's rule is exact for these cubic-or-lower integrands.
        let mid = 0.5 * (a + b);
        let mm = 0.5 * (ma + mb);
        let w = (b - a) / 6.0;
        let f = |p: u32| {
            w * (ma * a.powi(p as i32) + 4.0 * mm * mid.powi(p as i32) + mb * b.powi(p as i32))
        };
        Moments {
            m0: f(0),
            m1: f(1),
            m2: f(2),
        }
    }

    /// A point mass `m` at `x` with own inertia `j`.
    fn point(x: f64, m: f64, j: f64) -> Moments {
        Moments {
            m0: m,
            m1: m * x,
            m2: m * x * x + j,
        }
    }
}

fn body_moments(body: &Body) -> Moments {
    let mut mom = Moments::default();
    for w in body.stations.windows(2) {
        if w[1].x > w[0].x {
            mom.add(Moments::linear(
                body.core_station(w[0].x),
                body.core_station(w[1].x),
                w[0].mass_per_length,
                w[1].mass_per_length,
            ));
        }
    }
    for p in &body.point_masses {
        mom.add(Moments::point(
            body.core_station(p.x),
            p.mass,
            p.pitch_inertia,
        ));
    }
    for t in &body.tanks {
        let top = body.core_station(t.liquid_surface_station());
        let bottom = body.core_station(t.bottom);
        match t.shape {
            // A column too short to tell its ends apart in floating point is a point mass.
            TankShape::Cylinder if bottom <= top => {
                mom.add(Moments::point(bottom, t.liquid_mass, 0.0))
            }
            TankShape::Cylinder => {
                let mpl = t.liquid_mass / (bottom - top);
                mom.add(Moments::linear(top, bottom, mpl, mpl));
            }
            TankShape::Sphere => mom.add(sphere_liquid_moments(t.radius, t.density, top, bottom)),
        }
        mom.m2 += liquid_section_inertia(t);
    }
    mom
}

/// Liquid in a sphere whose bottom is at core station `bottom` and free surface at `top`: line density
/// ρπ(R² − (X − centre)²), a quadratic, so Simpson on the whole column is exact for m0 and m1 and the
/// quartic m2 needs the composite rule: 2-panel Simpson is exact to degree 3 only, so use Gauss–Legendre
/// with 3 points (exact to degree 5).
fn sphere_liquid_moments(radius: f64, density: f64, top: f64, bottom: f64) -> Moments {
    let centre = bottom - radius;
    let rho_line =
        |x: f64| density * std::f64::consts::PI * (radius * radius - (x - centre).powi(2));
    let half = 0.5 * (bottom - top);
    let mid = 0.5 * (bottom + top);
    let nodes = [
        (-(0.6f64).sqrt(), 5.0 / 9.0),
        (0.0, 8.0 / 9.0),
        ((0.6f64).sqrt(), 5.0 / 9.0),
    ];
    let mut mom = Moments::default();
    for (s, w) in nodes {
        let x = mid + half * s;
        let dm = half * w * rho_line(x);
        mom.add(Moments {
            m0: dm,
            m1: dm * x,
            m2: dm * x * x,
        });
    }
    mom
}

/// Pitch inertia of the frozen liquid's cross-sections about their own diameters, kg m²: each slice of
/// radius r and mass dm adds dm r²/4 (a thin disc), so a cylinder adds m_L R²/4 and with the column's
/// m_L h²/12 gives the rigid-cylinder m_L (3R² + h²)/12 that the slosh model preserves. The sphere's
/// ρπ/4 ∫ r⁴ dz has a quartic integrand: 3-point Gauss–Legendre is exact.
pub fn liquid_section_inertia(tank: &Tank) -> f64 {
    match tank.shape {
        TankShape::Cylinder => tank.liquid_mass * tank.radius * tank.radius / 4.0,
        TankShape::Sphere => {
            let r = tank.radius;
            let h = tank.liquid_depth();
            // z is the height above the sphere's bottom; r(z)² = R² − (z − R)².
            let r2 = |z: f64| r * r - (z - r).powi(2);
            let nodes = [
                (-(0.6f64).sqrt(), 5.0 / 9.0),
                (0.0, 8.0 / 9.0),
                ((0.6f64).sqrt(), 5.0 / 9.0),
            ];
            nodes
                .iter()
                .map(|(s, w)| {
                    let z = 0.5 * h * (1.0 + s);
                    0.5 * h * w * tank.density * std::f64::consts::PI * r2(z).powi(2) / 4.0
                })
                .sum()
        }
    }
}

/// Total mass, CG and pitch inertia of the vehicle, liquid frozen.
pub fn mass_properties(vehicle: &Vehicle) -> MassProperties {
    let mut mom = Moments::default();
    for body in &vehicle.bodies {
        mom.add(body_moments(body));
    }
    let cg = mom.m1 / mom.m0;
    MassProperties {
        mass: mom.m0,
        cg_core_x: cg,
        pitch_inertia: mom.m2 - mom.m0 * cg * cg,
    }
}
