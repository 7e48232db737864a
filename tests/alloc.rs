//! Heap allocations of the time simulation, counted by a global allocator that counts the
//! calls made on the thread under test (its own test target, so the counting allocator does
//! not sit under the rest of the suite).
//!
//! The loop of `sim::engine::run` must not allocate: the run of the example over 1.1 s and
//! over 0.1 s make the same number of allocations (all of them in the run's set-up: the state,
//! the work spaces, the histories reserved in full), so the 10 000 samples in between make
//! none. The multibody right-hand side and output are checked alone as well.

use ambrotor::erom::{Direction, Erom};
use ambrotor::fe::FeModel;
use ambrotor::multibody::{MultibodyModel, SpinDrive};
use ambrotor::sim::{ControllerKind, Scenario, SignalChain, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone while a thread exits.
    let _ = ON.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations (alloc, alloc_zeroed, realloc) `f` makes on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    COUNT.with(|c| c.set(0));
    ON.with(|on| on.set(true));
    let out = f();
    ON.with(|on| on.set(false));
    (out, COUNT.with(|c| c.get()))
}

fn example() -> (ambrotor::input::RotorSpec, FeModel) {
    let spec = ambrotor::input::load(std::path::Path::new("examples/seed_rotor.toml")).unwrap();
    let fe = FeModel::new(&spec);
    (spec, fe)
}

/// `rhs_into` and `output_into` allocate nothing, torque- and speed-driven (1000 calls each).
#[test]
fn multibody_right_hand_side_does_not_allocate() {
    let (spec, fe) = example();
    let erom = Erom::identify_checked(&spec, &fe).unwrap();
    let stations = [(0.5582, Direction::X), (0.19539, Direction::Y)];
    for drive in [SpinDrive::Torque, SpinDrive::Speed] {
        let model = MultibodyModel::new(&erom, &stations, &stations)
            .unwrap()
            .with_gravity(9.81)
            .unwrap()
            .with_drive(drive);
        let (mut x, mut u) = model.equilibrium(300.0).unwrap();
        x[0] = 1e-3;
        x[6] = 0.2;
        u[0] = 5.0;
        u[1] = -3.0;
        let mut w = model.work();
        let mut dx = vec![0.0; model.n_states()];
        let mut y = vec![0.0; model.n_outputs()];
        let ((), count) = allocations(|| {
            for k in 0..1000 {
                x[model.q_offset() + 8] = 1e-6 * k as f64;
                model.rhs_into(&x, &u, &mut dx, &mut w);
                model.output_into(&x, &mut y);
            }
        });
        assert!(dx.iter().chain(&y).all(|v| v.is_finite()));
        assert_eq!(
            count, 0,
            "{drive:?}: allocations in 1000 rhs + output calls"
        );
    }
}

/// The example's run-up under PID and under LQG: no allocation in the 10 000 samples between
/// 0.1 s and 1.1 s. The set-up's count (independent of the duration) is printed.
#[test]
fn runup_loop_does_not_allocate() {
    let (spec, fe) = example();
    let chain = SignalChain::from_spec(&spec).unwrap();
    let mut sim = Simulation::new(&spec, &fe, chain).unwrap();
    sim.with_default_unbalance(&spec, &fe).unwrap();
    for kind in [ControllerKind::Pid, ControllerKind::Lqg] {
        let mut counts = Vec::new();
        for duration_s in [0.1, 1.1] {
            let mut ctrl = sim.controller(kind).unwrap();
            let mut opt = sim.options(Scenario::Runup);
            opt.duration_s = duration_s;
            let (r, count) = allocations(|| sim.run(&mut ctrl, &opt, |_, _| {}).unwrap());
            assert_eq!(r.diverged_at_s, None, "{kind:?}");
            assert!(r.speed_hz.len() as f64 >= duration_s * 1e4 - 1.0);
            counts.push(count);
        }
        println!("{kind:?}: run set-up {} allocations", counts[0]);
        assert_eq!(
            counts[1], counts[0],
            "{kind:?}: allocations in the 10 000 samples from 0.1 s to 1.1 s"
        );
    }
}
