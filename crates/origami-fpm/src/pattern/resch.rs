//! The triangular Resch pattern with n loops, exactly as `docs/design/paper-notes.md` specifies.
//!
//! Vertices are addressed by integer coordinates `(X, Y)` in thirds of the tuck lattice basis
//! `u = √3a(cos 30°, sin 30°)`, `v = √3a(0, 1)`: the point is `(X·u + Y·v)/3`. Tuck (i, j) has its
//! centre at `(3i, 3j)`; every other vertex is exactly one tuck's edge midpoint, which its
//! residue class mod 3 tells. Exact integer keys make the topology free of rounding.
//!
//! Tucks are numbered by ring, then by the polar angle of their centre in [0°, 360°) from +x.

use super::{edge_key, Assignment, CreaseInfo, CreaseKind, Pattern, Tuck};
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::collections::{BTreeMap, HashMap, HashSet};

/// Lattice coordinates in thirds of the tuck basis.
type Lat = (i64, i64);

/// Number of tucks of the n-loop pattern: 1 + 3n(n−1).
pub fn tuck_count(loops: u32) -> u64 {
    let n = loops as u64;
    n.saturating_sub(1)
        .saturating_mul(n)
        .saturating_mul(3)
        .saturating_add(1)
}

/// Particles, bars, creases and panels of the n-loop pattern (every tuck brings 4 particles,
/// 12 bars, 12 creases and 8 panels; the outer ring of top triangles adds the rest).
pub fn element_counts(loops: u32) -> [u64; 4] {
    let (t, n) = (tuck_count(loops), loops as u64);
    let add = |per_tuck: u64, per_loop: u64, less: u64| {
        t.saturating_mul(per_tuck)
            .saturating_add(per_loop.saturating_mul(n))
            .saturating_sub(less)
    };
    [add(4, 12, 3), add(12, 18, 6), add(12, 0, 0), add(8, 6, 2)]
}

/// Vertex–panel and edge–edge candidate pairs of the contact broad phase per tuck in the
/// folded start state, where the tuck panels lie pressed together (a property of the folded
/// tuck's geometry at the default margin; boundary tucks have a few fewer).
pub const CANDIDATES_PER_TUCK: [u64; 2] = [30, 102];

/// Resident bytes of the program itself (code, libraries, thread stacks), bytes.
const BASE_BYTES: u64 = 4 << 20;

/// Bytes per particle, bar, crease and panel at the peak of the model build: the pattern
/// (flat, start and folded positions, 72 per particle; the lattice index and coordinates, 48;
/// the crease map, 60 per crease; the panels and the set of top triangles), the build's edge map
/// (an entry and the list of its panels, 80 per bar), the elements and spring properties being
/// collected (88 per crease) and the model arrays they fill (68 per particle, 32 per bar with
/// its force slots, 90 per crease with its slots and symmetries, 12 per panel).
pub const BUILD_BYTES: [u64; 4] = [196, 112, 238, 56];

/// Bytes per particle, bar, crease and panel that a run adds: the state (positions, previous
/// positions, velocities: 72 per particle; angle and direction: 24 per crease), the stepper's
/// next positions (24 per particle) and force slots (2 × 24 per bar, 4 × 24 per crease, and
/// their energies), and the model kept beside them (as in [`BUILD_BYTES`]).
pub const RUN_BYTES: [u64; 4] = [164, 88, 226, 12];

/// With contact: bytes per particle (impulses, anchors, reaches, travels, triggers, the last
/// positions, tie groups and flags of the contact workspace and the contact model's index,
/// 150) and per crease (hinge triggers, the panels on either side, 25).
pub const CONTACT_ELEMENT_BYTES: [u64; 2] = [150, 25];

/// With contact: bytes per candidate pair: its list entry with its particles (48), trigger tier
/// (1), resting plane (32), particle index (16) and generation stamps (16), clearance (12), a
/// first pass's check (120), and, since in the folded start nearly every pair is an event in the
/// first steps, an event (56) and its row in the contact solve (the row, four Jacobian entries
/// and the solver's vectors: 209).
pub const CANDIDATE_BYTES: u64 = 510;

/// Memory a run of the n-loop pattern needs at its peak, bytes, from the buffers it allocates
/// per particle, bar, crease and panel and, with `contact`, per candidate pair: the model build,
/// then the run's state, workspace and contact lists on top (the build's peak stays resident).
/// Scene validation refuses a scene whose estimate exceeds the available memory before anything
/// is built.
pub fn estimated_bytes(loops: u32, contact: bool) -> u64 {
    let counts = element_counts(loops);
    let dot = |bytes: &[u64], counts: &[u64]| {
        bytes
            .iter()
            .zip(counts)
            .fold(0u64, |sum, (b, c)| sum.saturating_add(b.saturating_mul(*c)))
    };
    let mut need = BASE_BYTES
        .saturating_add(dot(&BUILD_BYTES, &counts))
        .saturating_add(dot(&RUN_BYTES, &counts));
    if contact {
        let pairs = tuck_count(loops).saturating_mul(CANDIDATES_PER_TUCK[0] + CANDIDATES_PER_TUCK[1]);
        need = need
            .saturating_add(dot(&CONTACT_ELEMENT_BYTES, &[counts[0], counts[2]]))
            .saturating_add(pairs.saturating_mul(CANDIDATE_BYTES));
    }
    need
}

/// Hex ring of tuck (i, j): its distance from the centre tuck.
pub fn ring(i: i64, j: i64) -> u32 {
    i.abs().max(j.abs()).max((i + j).abs()) as u32
}

/// Flat position of lattice point `p` for top-triangle side `a`, m.
fn flat_position(a: f64, (x, y): Lat) -> Vector3<f64> {
    let (x, y) = (x as f64, y as f64);
    Vector3::new(a * x / 2.0, a * 3f64.sqrt() * (x + 2.0 * y) / 6.0, 0.0)
}

/// What a vertex is: a tuck centre, or the edge midpoint of a tuck.
enum Role {
    Centre(i64, i64),
    Midpoint(i64, i64),
}

fn role((x, y): Lat) -> Option<Role> {
    match (x.rem_euclid(3), y.rem_euclid(3)) {
        (0, 0) => Some(Role::Centre(x / 3, y / 3)),
        (0, 2) => Some(Role::Midpoint(x / 3, (y + 1) / 3)),
        (1, 0) => Some(Role::Midpoint((x - 1) / 3, y / 3)),
        (2, 1) => Some(Role::Midpoint((x + 1) / 3, (y - 1) / 3)),
        _ => None,
    }
}

/// Closed-form fully folded position (`docs/design/paper-notes.md`, "Fully folded state"), m.
fn folded_position(a: f64, p: Lat) -> Vector3<f64> {
    let s3 = 3f64.sqrt();
    match role(p).expect("every generated vertex has a role") {
        Role::Centre(i, j) => flat_position(a, (3 * i, 3 * j)) / s3 - Vector3::new(0.0, 0.0, a / s3),
        Role::Midpoint(i, j) => flat_position(a, (3 * i, 3 * j)) / s3,
    }
}

/// The six boundary vertices of tuck (i, j), counter-clockwise from the midpoint at 30°:
/// P30, Q90, P150, Q210, P270, Q330 (even index = edge midpoint P, odd = corner Q).
fn tuck_boundary(i: i64, j: i64) -> [Lat; 6] {
    let (x, y) = (3 * i, 3 * j);
    [
        (x + 1, y),
        (x, y + 2),
        (x - 1, y + 1),
        (x - 2, y),
        (x, y - 1),
        (x + 2, y - 2),
    ]
}

/// Rotation by −60° in lattice coordinates (u → u − v, v → u).
fn rot_m60((x, y): Lat) -> Lat {
    (x + y, -x)
}

/// Rotation by 120° about the centre tuck (u → v − u, v → −u).
fn rot_120((x, y): Lat) -> Lat {
    (-x - y, x)
}

/// Mirror about the y axis (the line through the corner direction 90°).
fn mirror((x, y): Lat) -> Lat {
    (-x, x + y)
}

/// Builds the n-loop triangular Resch pattern with top-triangle side `side` (m), starting
/// from the fully folded state with every Y crease opened by about `opening` (rad), except
/// those of the tucks (lattice coordinates) in `closed`, which stay exactly folded (locks).
///
/// The opening moves each tuck's three edge midpoints outward from the tuck axis, along the
/// bisector of the two fins they belong to, by `opening·a/(2√3)`: a fin's wing tip sits a/2
/// from its Y crease and each of the two wings moves √3/2 of that distance out of the fin
/// plane. It keeps the D3 symmetry. It is not an isometry: the tuck half-edges shorten by
/// about `shift/2`, which stores a strain energy ∝ opening² (≈ 0.6% of the spring energy at
/// 0.05°, ≈ 0.1% at the default 0.02°) that the bars give back as vibration in the first steps; the energy ledger counts
/// it from t = 0. (Projecting the pushed state back onto the bar lengths closes the opening
/// again: the fully folded state is a singular point of the mechanism.)
pub fn build(loops: u32, side: f64, opening: f64, closed: &[(i32, i32)]) -> Result<Pattern> {
    if loops == 0 {
        return Err(Error::invalid("pattern.loops", loops, "needs at least 1 loop"));
    }
    let a = side;
    let n = loops as i64 - 1;
    let mut tucks_ij: Vec<(i64, i64)> = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            if ring(i, j) as i64 <= n {
                tucks_ij.push((i, j));
            }
        }
    }
    let angle = |&(i, j): &(i64, i64)| {
        let c = flat_position(a, (3 * i, 3 * j));
        if i == 0 && j == 0 {
            0.0
        } else {
            c.y.atan2(c.x).rem_euclid(std::f64::consts::TAU)
        }
    };
    tucks_ij.sort_by(|p, q| ring(p.0, p.1).cmp(&ring(q.0, q.1)).then(angle(p).total_cmp(&angle(q))));

    let mut index: HashMap<Lat, u32> = HashMap::new();
    let mut coords: Vec<Lat> = Vec::new();
    let mut id = |p: Lat, coords: &mut Vec<Lat>| -> u32 {
        *index.entry(p).or_insert_with(|| {
            coords.push(p);
            (coords.len() - 1) as u32
        })
    };
    let mut panels: Vec<[u32; 3]> = Vec::new();
    let mut creases: BTreeMap<(u32, u32), CreaseInfo> = BTreeMap::new();
    let mut tucks: Vec<Tuck> = Vec::new();
    let mut top_triangles: Vec<[Lat; 3]> = Vec::new();
    let mut seen_top: HashSet<[Lat; 3]> = HashSet::new();

    for (t, &(i, j)) in tucks_ij.iter().enumerate() {
        let t = t as u32;
        let c = id((3 * i, 3 * j), &mut coords);
        tucks.push(Tuck {
            lattice: (i as i32, j as i32),
            ring: ring(i, j),
            centre: c,
        });
        let boundary = tuck_boundary(i, j);
        let b: Vec<u32> = boundary.iter().map(|&p| id(p, &mut coords)).collect();
        for k in 0..6 {
            let k1 = (k + 1) % 6;
            panels.push([c, b[k], b[k1]]);
            let (kind, assignment) = if k % 2 == 0 {
                (CreaseKind::Axis, Assignment::Mountain)
            } else {
                (CreaseKind::Y, Assignment::Valley)
            };
            creases.insert(
                edge_key(c, b[k]),
                CreaseInfo {
                    kind,
                    assignment,
                    tuck: Some(t),
                    neutral: None,
                },
            );
            creases.insert(
                edge_key(b[k], b[k1]),
                CreaseInfo {
                    kind: CreaseKind::TuckEdge,
                    assignment: Assignment::Mountain,
                    tuck: Some(t),
                    neutral: None,
                },
            );
            // The top triangle on the outer side of the half-edge b[k] → b[k1].
            let (p, q) = (boundary[k], boundary[k1]);
            let d = rot_m60((q.0 - p.0, q.1 - p.1));
            let r = (p.0 + d.0, p.1 + d.1);
            let mut key = [p, q, r];
            key.sort();
            if seen_top.insert(key) {
                top_triangles.push([p, r, q]);
            }
        }
    }
    for tri in &top_triangles {
        let ids = [
            id(tri[0], &mut coords),
            id(tri[1], &mut coords),
            id(tri[2], &mut coords),
        ];
        panels.push(ids);
    }

    let flat: Vec<Vector3<f64>> = coords.iter().map(|&p| flat_position(a, p)).collect();
    let folded: Vec<Vector3<f64>> = coords.iter().map(|&p| folded_position(a, p)).collect();

    // Open the Y creases: move every tuck's midpoints out along the bisector of their fins,
    // also for the tucks just outside the pattern, whose three midpoints (corners of boundary
    // tucks) would otherwise stay coincident.
    let mut initial = folded.clone();
    let shift = opening * a / (2.0 * 3f64.sqrt());
    for (p, &lat) in coords.iter().enumerate() {
        let Some(Role::Midpoint(i, j)) = role(lat) else {
            continue;
        };
        if closed.contains(&(i as i32, j as i32)) {
            continue;
        }
        let boundary = tuck_boundary(i, j);
        let k = boundary
            .iter()
            .position(|&q| q == lat)
            .expect("a midpoint lies on its tuck");
        let qa = folded_position(a, boundary[(k + 5) % 6]);
        let qb = folded_position(a, boundary[k + 1]);
        let bisector = (qa - folded[p]) + (qb - folded[p]);
        initial[p] += bisector.normalize() * shift;
    }

    let mut symmetries = Vec::new();
    for map in [rot_120 as fn(Lat) -> Lat, mirror] {
        let perm: Option<Vec<u32>> = coords.iter().map(|&p| index.get(&map(p)).copied()).collect();
        symmetries.push(perm.ok_or_else(|| Error::InvalidPattern("Resch pattern is not D3-symmetric".into()))?);
    }

    Ok(Pattern {
        flat,
        initial,
        folded,
        panels,
        creases,
        tucks,
        symmetries,
    })
}
