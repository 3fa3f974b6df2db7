//! Where a horizon's tasks run: on a pool of threads where the build has them (the `threads`
//! feature; not the WebAssembly build, which plans on its worker's one thread).

#[cfg(feature = "threads")]
mod pool {
    use crate::plan::search::{Executor, Found};
    use rayon::prelude::*;

    /// A pool of threads for one plan.
    pub struct Threads(rayon::ThreadPool);

    impl Threads {
        /// A pool of `n` threads (0: one per core), or `None` for one (run on the caller's).
        pub fn new(n: usize) -> Option<Threads> {
            if n == 1 {
                return None;
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .ok()
                .map(Threads)
        }
    }

    impl Executor for Threads {
        fn width(&self) -> usize {
            self.0.current_num_threads()
        }
        fn run(&self, tasks: usize, task: &(dyn Fn(usize) -> Found + Sync)) -> Vec<Found> {
            // collect() keeps task order whatever thread ran each.
            self.0
                .install(|| (0..tasks).into_par_iter().map(task).collect())
        }
    }
}

#[cfg(not(feature = "threads"))]
mod pool {
    use crate::plan::search::{Executor, Found};

    /// No threads in this build: never made.
    pub enum Threads {}

    impl Threads {
        pub fn new(_: usize) -> Option<Threads> {
            None
        }
    }

    impl Executor for Threads {
        fn width(&self) -> usize {
            match *self {}
        }
        fn run(&self, _: usize, _: &(dyn Fn(usize) -> Found + Sync)) -> Vec<Found> {
            match *self {}
        }
    }
}

pub use pool::Threads;
