//! [`Execution`]: how one app's hot loops run — split over the compute pool or on one thread,
//! with the CPU's widest SIMD loops or only the baseline ones. Every choice gives bit-identical
//! results; the choice exists so that tests can check that, and so that the wide loops can be
//! measured against the baseline.
//!
//! It is a resource of the app, not a process-wide switch: each of the crate's systems that
//! splits work or runs SIMD loops reads it and runs its body in [`Execution::scope`], which
//! holds it for the calling thread and hands it to every task the parallel helpers spawn. Two
//! apps in one process (two tests running at once) do not see each other's choice.

use core::cell::Cell;

use bevy::prelude::*;

/// How the crate's hot loops run in one app — split over the compute pool or on one thread, with
/// the CPU's widest SIMD loops or only the baseline ones — as a resource of the app. Every choice
/// gives bit-identical results; it exists so that tests can check that, and so that the wide
/// loops can be measured against the baseline. Each of the crate's systems that splits work or
/// runs SIMD loops runs its body in [`scope`](Self::scope), which hands the choice to the tasks
/// it spawns, so two apps in one process (two tests at once) do not see each other's.
///
/// The default: in parallel chunks from [`PARALLEL_MIN`](super::par::PARALLEL_MIN) items on,
/// with the widest SIMD the CPU has.
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct Execution {
    /// Run every loop on the calling thread, in one piece.
    pub serial: bool,
    /// Run only the baseline loops (no AVX2 or AVX-512).
    pub baseline_simd: bool,
}

thread_local! {
    static CURRENT: Cell<Execution> = const {
        Cell::new(Execution {
            serial: false,
            baseline_simd: false,
        })
    };
}

/// Puts the thread's previous choice back when dropped (also on a panic).
struct Restore(Execution);

impl Drop for Restore {
    fn drop(&mut self) {
        CURRENT.with(|c| c.set(self.0));
    }
}

impl Execution {
    /// Runs `f` with this choice on the calling thread (and in the tasks the crate's parallel
    /// helpers spawn from it); the thread's previous choice is back afterwards.
    pub fn scope<R>(self, f: impl FnOnce() -> R) -> R {
        let _restore = Restore(CURRENT.with(|c| c.replace(self)));
        f()
    }

    /// The choice in force on this thread.
    pub fn current() -> Self {
        CURRENT.with(Cell::get)
    }

    /// The app's choice (the default without the resource), for a system to run its body in.
    pub(crate) fn of(res: Option<&Execution>) -> Self {
        res.copied().unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scope_holds_its_choice_and_restores_the_last() {
        let serial = Execution {
            serial: true,
            ..default()
        };
        assert_eq!(Execution::current(), Execution::default());
        serial.scope(|| {
            assert!(Execution::current().serial);
            Execution::default().scope(|| assert!(!Execution::current().serial));
            assert!(Execution::current().serial);
        });
        assert_eq!(Execution::current(), Execution::default());
        let caught = std::panic::catch_unwind(|| serial.scope(|| panic!("inside")));
        assert!(caught.is_err());
        assert_eq!(
            Execution::current(),
            Execution::default(),
            "restored on a panic"
        );
    }
}
