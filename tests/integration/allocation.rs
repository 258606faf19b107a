//! After a reset, a step allocates nothing: the response row, the action log and the reward
//! terms go into room the reset made. Counted by this test binary's global allocator, on the
//! counting thread alone; the last step, which rates the run and writes its summary, is apart.
//! A reset reuses the last episode's state.

use super::env::{nominal, setup};
use neckgym::env::config::{ActionScale, EnvConfig, Task};
use neckgym::env::{Env, ResetOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        }
    });
}

// SAFETY: every call is passed to the system allocator unchanged; counting touches only
// const-initialised thread-locals, which allocate nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The allocations `f` makes on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    let out = f();
    COUNTING.with(|on| on.set(false));
    (out, ALLOCATIONS.with(Cell::get))
}

/// Each step of a whole episode but the last: the allocations it made.
fn per_step(config: EnvConfig, scenario: &str, action: f32) -> Vec<usize> {
    let sh = setup(config);
    let mut env = Env::new(sh.clone());
    let mut obs = vec![0.0; sh.observation_len()];
    let a = vec![action; sh.actions.len()];
    env.reset(Some(0), &nominal(scenario), &mut obs).unwrap();
    let mut counts = Vec::with_capacity(1000);
    loop {
        let (outcome, n) = allocations(|| env.step(&a, &mut obs).unwrap());
        if outcome.terminated || outcome.truncated {
            assert!(
                outcome.summary.is_some(),
                "the last step summarises the run"
            );
            return counts;
        }
        counts.push(n);
    }
}

/// The counter counts: a Vec of one f64 is one allocation (a counter that never counted would
/// pass the tests below on anything).
#[test]
fn the_counter_sees_an_allocation() {
    let (v, n) = allocations(|| vec![1.0f64]);
    assert_eq!((v.len(), n), (1, 1));
}

/// Property: every step of a track episode (the NBDL 15 g mean, 1 ms steps) and of a protect
/// episode correcting a recipe under an effort cap (its residual, budget and gate paths) after
/// the reset allocates nothing, the episode's last step apart.
#[test]
fn a_step_after_reset_allocates_nothing() {
    let track = per_step(EnvConfig::default(), "nbdl-15g-frontal", 0.3);
    let protect = EnvConfig {
        scenarios: vec!["lateral-7g@300deg".into()],
        task: Task::Protect,
        reaction_latency_ms: Some(25.0),
        baseline_recipe: Some("reflex-step:level=0.5".into()),
        baseline_effort_budget: Some(1.0),
        effort_cap: true,
        action_scale: ActionScale::Symmetric,
        ..EnvConfig::default()
    };
    let protect = per_step(protect, "lateral-7g@300deg", 0.2);
    for (name, counts) in [("track", &track), ("protect", &protect)] {
        assert!(counts.len() > 100, "{name}: {} steps", counts.len());
        let allocating: Vec<_> = counts.iter().enumerate().filter(|(_, &n)| n > 0).collect();
        assert!(
            allocating.is_empty(),
            "{name}: steps (index, allocations) {allocating:?}"
        );
    }
}

/// Property: a reset reuses the env's `Data` and recorder in place (their ~130 kB and 390
/// column names were rebuilt at every reset, 903 allocations): what it still allocates is the
/// episode's own, the jittered pulse's copy (71) and the tracked channels' filtered targets,
/// and a reset of the protect task, which tracks nothing, allocates less still.
#[test]
fn a_reset_reuses_the_state_of_the_last_episode() {
    let reset = |config: EnvConfig| {
        let sh = setup(config);
        let mut env = Env::new(sh.clone());
        let mut obs = vec![0.0; sh.observation_len()];
        let options = ResetOptions::default(); // jittered: a perturbed copy of the pulse
        env.reset(Some(0), &options, &mut obs).unwrap();
        allocations(|| env.reset(Some(1), &options, &mut obs).unwrap()).1
    };
    let track = reset(EnvConfig::default());
    let protect = reset(EnvConfig {
        scenarios: vec!["lateral-7g@300deg".into()],
        task: Task::Protect,
        ..EnvConfig::default()
    });
    assert!(track <= 250, "track: {track} allocations");
    assert!(protect <= 100, "protect: {protect} allocations");
}
