//! Contact after a lock is released: the particles a tie held at one point part, and the
//! panels that met there must not pass through each other as they do.

use crate::support::penetration::penetrations;
use crate::support::{axis_ad_lock, resch_paper};
use origami_fpm::analysis::energy::EnergySample;
use origami_fpm::model::ContactMode;
use origami_fpm::{run, Flow, Model, Observer, State};

/// Runs the independent penetration check on every sample from `after` (s) on: samples
/// checked, samples with a penetration, the most panel pairs in one sample, the deepest (m).
struct AfterRelease {
    after: f64,
    tol: f64,
    frames: u64,
    bad_frames: u64,
    most: usize,
    deepest: f64,
}

impl AfterRelease {
    fn new(after: f64, tol: f64) -> AfterRelease {
        AfterRelease {
            after,
            tol,
            frames: 0,
            bad_frames: 0,
            most: 0,
            deepest: 0.0,
        }
    }
}

impl Observer for AfterRelease {
    fn observe(&mut self, model: &Model, state: &State, _: &EnergySample) -> Flow {
        if state.time >= self.after {
            self.frames += 1;
            let found = penetrations(model, state, self.tol);
            self.bad_frames += u64::from(!found.is_empty());
            self.most = self.most.max(found.len());
            self.deepest = found.iter().map(|p| p.depth).fold(self.deepest, f64::max);
        }
        Flow::Continue
    }
}

/// The 4-loop θN = 120° pattern in the paper's regime with contact "auto" and the AD-axis
/// tucks locked until 1 s, run to 3 s: every locked crease starts at θ = 0 (exactly folded,
/// its dihedral is 0 or 2π by rounding alone; on 2π its spring would open the flap the other
/// way, through its neighbours, once released), and no panel pair is through another on any
/// sample (every 50 ms) from the release on.
#[test]
fn panels_stay_apart_after_a_lock_is_released() {
    let release = 1.0;
    let mut s = resch_paper(4);
    s.creases.neutral_angle_deg = 120.0;
    s.contact.mode = ContactMode::Auto;
    s.solver.t_end = 3.0;
    s.solver.sample_interval = 0.05;
    s.crease_group.push(axis_ad_lock(Some(release)));
    let model = origami_fpm::compile(&s).unwrap();
    let locked = &model.constraints.as_ref().unwrap().locked_crease;
    let start: Vec<f64> = (0..model.creases())
        .filter(|&c| locked[c])
        .map(|c| model.crease_initial[c])
        .collect();
    assert_eq!(start.len(), 21, "Y creases of the 7 AD-axis tucks");
    assert!(
        start.iter().all(|t| t.abs() < 1e-12),
        "locked creases start at {start:?} rad"
    );
    let mut state = State::new(&model);
    let mut watch = AfterRelease::new(release, 1e-9 * s.pattern.side);
    run(&model, &mut state, &mut watch).unwrap();
    eprintln!(
        "4 loops, AD locks released at {release} s: penetrations on {} of {} samples, up to {} pairs, deepest {:.3e} m",
        watch.bad_frames, watch.frames, watch.most, watch.deepest
    );
    assert_eq!(watch.frames, 41, "samples from the release to 3 s");
    assert_eq!(
        (watch.bad_frames, watch.deepest),
        (0, 0.0),
        "panels through each other after the release"
    );
}
