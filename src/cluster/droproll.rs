//! Drop and roll under a central gravity (the design notes, "Drop and
//! roll"): a sphere comes in along a line through the origin until it
//! touches the cluster, then rolls towards the origin on its supports until
//! it rests on three of them (two in 2D).
//!
//! The motion is quasi-static: the velocity is the projection of gravity
//! (towards the origin) onto the cone of directions that penetrate no
//! support, v = -u + sum mu_i n_i with mu >= 0 (u = p / |p| is "up", n_i the
//! unit normals from the supports to the sphere). The supports with mu_i > 0
//! are kept, the others let go; mu_i is the support's reaction, so "the
//! non-negative decomposition of the upward direction on the contact
//! normals" decides which supports are kept, at every event. With no
//! support the sphere falls radially, with one it rolls on a great circle of
//! the support's contact sphere, with two on the circle of points touching
//! both, and it rests where v = 0.
//!
//! Every event along a path is a root of a cos t + b sin t = c (or, falling,
//! of a quadratic), solved in closed form: touching a new sphere, a support's
//! reaction reaching zero, or the lowest point of the path.

use super::local::{grow, Rule};
use super::{random_unit, Cluster, ClusterMethod};
use crate::cluster::tuning::{MAX_EVENTS, TIE, TOUCH};
use crate::geom::vector::{add, cross, dot, norm2, scale, sub, Vec3};
use crate::geom::Dim;
use rand_chacha::ChaCha8Rng;

/// Spheres dropped per cluster by default: the smallest number, scanned in
/// steps of 50 (3D) and 20 (2D), after which shells 0 to 2 no longer
/// changed when more were dropped; later spheres land farther out. 3D: 400
/// drops left 8 of 1000 clusters still changing by 1500 drops, 500 none.
/// 2D: 80 drops left 1 and 4 of 1000 clusters (seeds 1 and 5) changing by
/// 400 drops, 100 none.
/// Checked by a test in `ensemble.rs`.
pub fn default_drops(dim: Dim) -> u32 {
    if dim == Dim::Three {
        500
    } else {
        100
    }
}
/// Drop and roll with its number of drops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DropRoll {
    pub drops: u32,
}

impl ClusterMethod for DropRoll {
    /// The drops fix how far the cluster grows, so `shells` is not used.
    fn grow(&self, dim: Dim, _shells: u32, rng: &mut ChaCha8Rng, _: &dyn Fn(u32)) -> Cluster {
        drop_cluster(dim, self.drops, rng)
    }
}

/// What happened along the way (for tests and diagnostics).
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// Touched sphere k.
    Touch(usize),
    /// The supports kept after an event, by index.
    Supports(Vec<usize>),
}

/// Where a dropped sphere came to rest, and the events on the way.
#[derive(Clone, Debug)]
pub struct Rest {
    pub position: Vec3,
    pub supports: Vec<usize>,
    pub events: Vec<Event>,
}

/// Why a sphere did not come to rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unsettled {
    /// It met nothing on its way to the origin.
    FellThrough,
    /// More than [`MAX_EVENTS`] events.
    TooManyEvents,
}

/// A drop-and-roll cluster in `dim` dimensions: the central sphere's first
/// shell parked to saturation, then `drops` spheres dropped from uniformly
/// random directions and rolled to rest. Spheres that do not settle are
/// counted in `unsettled` and not kept.
pub fn drop_cluster(dim: Dim, drops: u32, rng: &mut ChaCha8Rng) -> Cluster {
    let mut cluster = grow(Rule::Park, dim, 1, rng);
    for _ in 0..drops {
        let direction = random_unit(dim, rng);
        match drop_and_roll(&cluster.centres, &direction) {
            Ok(rest) => {
                cluster.centres.push(rest.position);
                cluster.built_shell.push(u32::MAX);
            }
            Err(_) => cluster.unsettled += 1,
        }
    }
    cluster
}

/// Drops a sphere onto `spheres` from far out along the unit vector
/// `direction`, and rolls it to rest.
pub fn drop_and_roll(spheres: &[Vec3], direction: &Vec3) -> Result<Rest, Unsettled> {
    let far = spheres.iter().map(|c| norm2(c).sqrt()).fold(0.0, f64::max) + 2.0;
    let mut p = scale(direction, far);
    let mut touching: Vec<usize> = Vec::new();
    let mut events = Vec::new();
    for _ in 0..MAX_EVENTS {
        let supports = kept_supports(&p, spheres, &touching);
        events.push(Event::Supports(supports.clone()));
        let next = match supports.len() {
            0 => Some(fall(&p, spheres, &touching).ok_or(Unsettled::FellThrough)?),
            1 => roll_on_one(&p, spheres, supports[0], &touching),
            2 => roll_on_two(&p, spheres, [supports[0], supports[1]], &touching),
            _ => None,
        };
        match next {
            None => {
                return Ok(Rest {
                    position: p,
                    supports,
                    events,
                })
            }
            Some((q, touched)) => {
                p = q;
                if let Some(k) = touched {
                    events.push(Event::Touch(k));
                }
                touching = (0..spheres.len())
                    .filter(|&k| (norm2(&sub(&p, &spheres[k])).sqrt() - 1.0).abs() <= TOUCH)
                    .collect();
            }
        }
    }
    Err(Unsettled::TooManyEvents)
}

/// The supports that push: the smallest set A of touching spheres with
/// v = -u + sum_A mu_i n_i, mu_i >= 0, n_i . v = 0 on A and n_j . v >= 0
/// off A (the KKT conditions of projecting -u on the feasible cone). An
/// empty result with v = 0 cannot happen (gravity is never zero); a set
/// whose v is zero is a rest, reported by the path functions finding no
/// motion.
fn kept_supports(p: &Vec3, spheres: &[Vec3], touching: &[usize]) -> Vec<usize> {
    let u = unit(p);
    let normals: Vec<Vec3> = touching
        .iter()
        .map(|&k| unit(&sub(p, &spheres[k])))
        .collect();
    let m = touching.len();
    let mut subsets: Vec<Vec<usize>> = (0..1u32 << m)
        .map(|bits| {
            (0..m)
                .filter(|i| bits >> i & 1 == 1)
                .collect::<Vec<usize>>()
        })
        .filter(|s| s.len() <= 3)
        .collect();
    subsets.sort_by_key(|s| s.len());
    for s in subsets {
        let Some(mu) = reactions(&u, &s.iter().map(|&i| normals[i]).collect::<Vec<_>>()) else {
            continue;
        };
        if mu.iter().any(|&x| x < -TIE) {
            continue;
        }
        let mut v = scale(&u, -1.0);
        for (&i, &x) in s.iter().zip(&mu) {
            v = add(&v, &scale(&normals[i], x));
        }
        if (0..m).all(|j| s.contains(&j) || dot(&normals[j], &v) >= -TIE) {
            return s.iter().map(|&i| touching[i]).collect();
        }
    }
    // Degenerate contact sets (more than three spheres in a pocket): the
    // sphere is held; keep them all, which makes it rest.
    touching.to_vec()
}

/// mu with sum mu_i n_i the projection of u on span(n_i), or None when the
/// normals are dependent.
fn reactions(u: &Vec3, normals: &[Vec3]) -> Option<Vec<f64>> {
    let k = normals.len();
    let mut g = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for i in 0..k {
        b[i] = dot(&normals[i], u);
        for j in 0..k {
            g[i][j] = dot(&normals[i], &normals[j]);
        }
    }
    match k {
        0 => Some(vec![]),
        1 => Some(vec![b[0]]),
        2 => {
            let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
            (det.abs() > TIE).then(|| {
                vec![
                    (b[0] * g[1][1] - b[1] * g[0][1]) / det,
                    (g[0][0] * b[1] - g[1][0] * b[0]) / det,
                ]
            })
        }
        _ => {
            let det = dot(&normals[0], &cross(&normals[1], &normals[2]));
            (det.abs() > TIE).then(|| {
                // u = sum mu_i n_i exactly (three independent normals).
                let c = [
                    cross(&normals[1], &normals[2]),
                    cross(&normals[2], &normals[0]),
                    cross(&normals[0], &normals[1]),
                ];
                c.iter().map(|ci| dot(u, ci) / det).collect()
            })
        }
    }
}

/// Falling radially from p: the first sphere (not already touching) that
/// the sphere meets, and where.
fn fall(p: &Vec3, spheres: &[Vec3], touching: &[usize]) -> Option<(Vec3, Option<usize>)> {
    let r = norm2(p).sqrt();
    let u = scale(p, 1.0 / r);
    // |t u - c| = 1: t^2 - 2 t (u . c) + |c|^2 - 1 = 0; the larger root is
    // where the sphere, coming down from r, first touches c.
    let mut best: Option<(f64, usize)> = None;
    for (k, c) in spheres.iter().enumerate() {
        if touching.contains(&k) {
            continue;
        }
        let b = dot(&u, c);
        let disc = b * b - norm2(c) + 1.0;
        if disc < 0.0 {
            continue;
        }
        let t = b + disc.sqrt();
        if t <= r && best.is_none_or(|(s, _)| t > s) {
            best = Some((t, k));
        }
    }
    best.map(|(t, k)| (scale(&u, t), Some(k)))
}

/// The roots t in (0, limit] of a cos t + b sin t = c, smallest first.
fn roots(a: f64, b: f64, c: f64, limit: f64) -> Vec<f64> {
    let r = a.hypot(b);
    if r == 0.0 || c.abs() > r {
        return Vec::new();
    }
    let phase = b.atan2(a);
    let spread = (c / r).clamp(-1.0, 1.0).acos();
    let tau = std::f64::consts::TAU;
    let mut found: Vec<f64> = [phase - spread, phase + spread]
        .iter()
        .map(|t| t.rem_euclid(tau))
        .filter(|&t| t > TIE && t <= limit)
        .collect();
    found.sort_by(f64::total_cmp);
    found
}

/// The smallest t in (0, limit] with a cos t + b sin t = c.
fn first_root(a: f64, b: f64, c: f64, limit: f64) -> Option<f64> {
    roots(a, b, c, limit).first().copied()
}

/// Motion on the circle centre + radius (cos t e1 + sin t e2), from t = 0
/// towards smaller |p|, up to the first event: `releases` are the (a, b, c)
/// of reactions reaching zero, each sphere but the `supports` may be
/// touched. None when the sphere does not move (it rests).
#[allow(clippy::too_many_arguments)]
fn roll_on_circle(
    centre: &Vec3,
    radius: f64,
    e1: &Vec3,
    axis: &Vec3,
    spheres: &[Vec3],
    supports: &[usize],
    touching: &[usize],
    releases: &[(f64, f64, f64)],
) -> Option<(Vec3, Option<usize>)> {
    // |p|^2 changes as 2 radius (centre . w'); descend.
    let mut e2 = unit(&cross(axis, e1));
    let slope = dot(centre, &e2);
    if slope.abs() <= TIE * norm2(centre).sqrt().max(1.0) {
        return None;
    }
    if slope > 0.0 {
        e2 = scale(&e2, -1.0);
    }
    let (a0, b0) = (dot(centre, e1), dot(centre, &e2));
    // The lowest point of the path: centre . w' = 0, i.e. -a0 sin t + b0 cos t = 0.
    let lowest = first_root(b0, -a0, 0.0, std::f64::consts::TAU).unwrap_or(std::f64::consts::TAU);
    let mut end = (lowest, None);
    for &(a, b, c) in releases {
        if let Some(t) = first_root(a, b, c, end.0) {
            end = (t, None);
        }
    }
    // Every sphere may be touched, those touching now too (a support let go
    // may lie ahead on a curved path): the first root where the rolling
    // sphere comes closer, d . w' < 0, so that leaving one it touches is
    // no event.
    for (k, s) in spheres.iter().enumerate() {
        if supports.contains(&k) {
            continue; // at distance 1 all along
        }
        // |centre + radius w - s|^2 = 1.
        let d = sub(centre, s);
        let c = (1.0 - radius * radius - norm2(&d)) / (2.0 * radius);
        let (a, b) = (dot(&d, e1), dot(&d, &e2));
        let entering = |t: &f64| b * t.cos() - a * t.sin() < 0.0;
        let all = roots(a, b, c, end.0);
        let first = if touching.contains(&k) {
            all.into_iter().find(entering)
        } else {
            all.first().copied()
        };
        if let Some(t) = first {
            end = (t, Some(k));
        }
    }
    let (t, touched) = end;
    let w = add(&scale(e1, t.cos()), &scale(&e2, t.sin()));
    Some((add(centre, &scale(&w, radius)), touched))
}

/// Rolling on one support c: the great circle of c's contact sphere through
/// p and the origin. The support lets go where its reaction u . n, which is
/// proportional to c . w + 1, reaches zero.
fn roll_on_one(
    p: &Vec3,
    spheres: &[Vec3],
    c: usize,
    touching: &[usize],
) -> Option<(Vec3, Option<usize>)> {
    let centre = spheres[c];
    let e1 = unit(&sub(p, &centre));
    let axis = cross(&centre, &e1);
    if norm2(&axis) <= TIE * TIE * norm2(&centre).max(1.0) {
        // Straight above or below c: gravity along the normal, at rest.
        return None;
    }
    let e2 = unit(&cross(&axis, &e1));
    let sign = if dot(&centre, &e2) > 0.0 { -1.0 } else { 1.0 };
    // In the descending frame (e1, sign e2): c . w = -1.
    let release = (dot(&centre, &e1), sign * dot(&centre, &e2), -1.0);
    roll_on_circle(
        &centre,
        1.0,
        &e1,
        &unit(&axis),
        spheres,
        &[c],
        touching,
        &[release],
    )
}

/// Rolling on two supports: the circle of points at distance 1 from both.
/// With m the midpoint, h half their distance, a the axis and rho the
/// radius, the reactions are ((m . w + rho) / rho +- (m . a) / h) / 2; each
/// lets go where its reaction reaches zero.
fn roll_on_two(
    p: &Vec3,
    spheres: &[Vec3],
    pair: [usize; 2],
    touching: &[usize],
) -> Option<(Vec3, Option<usize>)> {
    let (c1, c2) = (spheres[pair[0]], spheres[pair[1]]);
    let m = scale(&add(&c1, &c2), 0.5);
    let a = unit(&sub(&c2, &c1));
    let h = 0.5 * norm2(&sub(&c2, &c1)).sqrt();
    let rho = (1.0 - h * h).max(0.0).sqrt();
    let e1 = unit(&sub(p, &m));
    let mut e2 = unit(&cross(&a, &e1));
    if dot(&m, &e2) > 0.0 {
        e2 = scale(&e2, -1.0);
    }
    let ma = dot(&m, &a);
    let (am, bm) = (dot(&m, &e1), dot(&m, &e2));
    let releases = [(am, bm, -rho - rho * ma / h), (am, bm, -rho + rho * ma / h)];
    roll_on_circle(&m, rho, &e1, &a, spheres, &pair, touching, &releases)
}

fn unit(v: &Vec3) -> Vec3 {
    scale(v, 1.0 / norm2(v).sqrt())
}

/// Whether a sphere at p resting on `supports` is stable under the central
/// gravity: the upward direction is a positive combination of the support
/// normals (three independent ones in 3D, two in 2D with z = 0).
pub fn stable(p: &Vec3, spheres: &[Vec3], supports: &[usize]) -> bool {
    let u = unit(p);
    let normals: Vec<Vec3> = supports
        .iter()
        .map(|&k| unit(&sub(p, &spheres[k])))
        .collect();
    let Some(mu) = reactions(&u, &normals) else {
        return false;
    };
    let mut rest = u;
    for (n, x) in normals.iter().zip(&mu) {
        rest = sub(&rest, &scale(n, *x));
    }
    mu.iter().all(|&x| x > 0.0) && norm2(&rest).sqrt() <= 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three spheres in a ring at height 3 above the central one; a sphere
    /// dropped off-axis lands on one, rolls into the groove of two and
    /// stops in the pocket of all three, on the axis at 3 + sqrt(1 - r^2).
    #[test]
    fn a_dropped_sphere_rolls_into_the_pocket_of_three() {
        let r = 0.6;
        let mut spheres = vec![[0.0; 3]];
        for k in 0..3 {
            let t = k as f64 * std::f64::consts::TAU / 3.0;
            spheres.push([r * t.cos(), r * t.sin(), 3.0]);
        }
        let rest = drop_and_roll(&spheres, &unit(&[0.08, 0.03, 1.0])).unwrap();
        let pocket = [0.0, 0.0, 3.0 + (1.0 - r * r).sqrt()];
        let error = norm2(&sub(&rest.position, &pocket)).sqrt();
        assert!(error < 1e-12, "rest {:?}, off by {error}", rest.position);
        let mut held = rest.supports.clone();
        held.sort();
        assert_eq!(held, vec![1, 2, 3]);
        assert!(stable(&rest.position, &spheres, &rest.supports));
        // Fall onto sphere 1, roll on it, touch a second, roll in their
        // groove, touch the third.
        let touches: Vec<usize> = rest
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Touch(k) => Some(*k),
                _ => None,
            })
            .collect();
        assert_eq!(touches.len(), 3, "{:?}", rest.events);
        assert_eq!(touches[0], 1);
        let supports: Vec<usize> = rest
            .events
            .iter()
            .filter_map(|e| match e {
                Event::Supports(s) => Some(s.len()),
                _ => None,
            })
            .collect();
        assert_eq!(supports, vec![0, 1, 2, 3], "{:?}", rest.events);
    }

    /// One sphere beside the central one: the dropped sphere rolls round it
    /// until gravity is tangent (c . w = -1), falls radially and rests on the
    /// central sphere at the unit vector of the release point.
    #[test]
    fn rolling_off_a_single_support_and_falling_on() {
        let c = [2.2, 0.0, 0.0];
        let spheres = vec![[0.0; 3], c];
        let rest = drop_and_roll(&spheres, &unit(&[1.0, 0.3, 0.0])).unwrap();
        let wx = -1.0 / 2.2;
        let release = [c[0] + wx, (1.0 - wx * wx).sqrt(), 0.0];
        let expected = unit(&release);
        let error = norm2(&sub(&rest.position, &expected)).sqrt();
        assert!(
            error < 1e-12,
            "rest {:?}, expected {expected:?}",
            rest.position
        );
        assert_eq!(rest.supports, vec![0]);
        assert_eq!(
            rest.events,
            vec![
                Event::Supports(vec![]),
                Event::Touch(1),
                Event::Supports(vec![1]),
                Event::Supports(vec![]),
                Event::Touch(0),
                Event::Supports(vec![0]),
            ]
        );
    }

    #[test]
    fn disks_rest_on_two() {
        // Two disks side by side above the central one, in the plane z = 0.
        let spheres = vec![[0.0; 3], [-0.55, 2.0, 0.0], [0.55, 2.0, 0.0]];
        let rest = drop_and_roll(&spheres, &unit(&[0.2, 1.0, 0.0])).unwrap();
        let pocket = [0.0, 2.0 + (1.0f64 - 0.55 * 0.55).sqrt(), 0.0];
        assert!(
            norm2(&sub(&rest.position, &pocket)).sqrt() < 1e-12,
            "{:?}",
            rest.position
        );
        assert!(stable(&rest.position, &spheres, &rest.supports));
    }

    /// Grown clusters: no overlaps, and every dropped sphere rests stably
    /// on at least three supports (two disks in 2D).
    #[test]
    fn dropped_spheres_rest_stably_without_overlap() {
        use rand::SeedableRng;
        for (dim, stream) in [
            (Dim::Three, 0),
            (Dim::Three, 1),
            (Dim::Two, 0),
            (Dim::Two, 1),
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(21);
            rng.set_stream(stream);
            let c = drop_cluster(dim, 120, &mut rng);
            let first = c.built_shell.iter().filter(|&&s| s != u32::MAX).count();
            for i in 0..c.centres.len() {
                for j in 0..i {
                    let d = norm2(&sub(&c.centres[i], &c.centres[j])).sqrt();
                    assert!(d >= 1.0 - 1e-9, "spheres {i} and {j} at {d}");
                }
            }
            for i in first..c.centres.len() {
                let below = &c.centres[..i];
                let p = c.centres[i];
                let supports: Vec<usize> = (0..i)
                    .filter(|&k| (norm2(&sub(&p, &below[k])).sqrt() - 1.0).abs() <= 1e-9)
                    .collect();
                assert!(supports.len() >= dim.count(), "sphere {i} on {supports:?}");
                let held = (0..supports.len()).any(|a| {
                    (a + 1..supports.len()).any(|b| {
                        if dim == Dim::Two {
                            return stable(&p, below, &[supports[a], supports[b]]);
                        }
                        (b + 1..supports.len())
                            .any(|e| stable(&p, below, &[supports[a], supports[b], supports[e]]))
                    })
                });
                assert!(held, "sphere {i} at {p:?} is not stable on {supports:?}");
            }
            assert_eq!(c.unsettled, 0);
        }
    }

    /// Seed 1, cluster 11: drop 11 rolled on spheres 9 and 12, touched 17
    /// and let 9 go; rolling on 12 and 17 its path curved back into 9,
    /// which, touching, was left out of the collision search, and it came to
    /// rest 0.06 deep in it. Every sphere of the first 500 drops of that
    /// cluster now keeps its distance.
    #[test]
    fn a_released_support_ahead_on_the_path_is_touched_not_passed() {
        use rand::SeedableRng;
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        rng.set_stream(11);
        let c = drop_cluster(Dim::Three, 500, &mut rng);
        for i in 0..c.centres.len() {
            for j in 0..i {
                let d = norm2(&sub(&c.centres[i], &c.centres[j])).sqrt();
                assert!(d >= 1.0 - 1e-9, "spheres {i} and {j} at {d}");
            }
        }
    }

    #[test]
    fn nothing_below_means_it_falls_through() {
        let spheres = vec![[5.0, 0.0, 0.0]];
        assert_eq!(
            drop_and_roll(&spheres, &[0.0, 0.0, 1.0]).unwrap_err(),
            Unsettled::FellThrough
        );
    }
}
