//! Data-parallel maps for the graph build: on every core where the build has threads (the
//! `threads` feature, rayon's global pool), in order on the caller's thread where it does not
//! (WebAssembly). Either way the output is in input order, so results are bit-identical
//! however many threads ran them.

/// `items.iter().map(f).collect()`, in parallel where threads exist.
#[cfg(feature = "threads")]
pub fn map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    use rayon::prelude::*;
    items.par_iter().map(f).collect()
}

#[cfg(not(feature = "threads"))]
pub fn map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync + Send) -> Vec<U> {
    items.iter().map(f).collect()
}

/// [`map`] with a clock (milliseconds) for each call of `f`: the caller's observer where the
/// calls run in turn on its thread, each thread's own monotonic clock where they run on many.
#[cfg(feature = "threads")]
pub fn map_clocked<T: Sync, U: Send>(
    items: &[T],
    _obs: &mut dyn crate::graph::Observer,
    f: impl Fn(&T, &mut dyn FnMut() -> f64) -> U + Sync + Send,
) -> Vec<U> {
    use rayon::prelude::*;
    items
        .par_iter()
        .map(|item| {
            let t0 = std::time::Instant::now();
            f(item, &mut || t0.elapsed().as_secs_f64() * 1e3)
        })
        .collect()
}

#[cfg(not(feature = "threads"))]
pub fn map_clocked<T: Sync, U: Send>(
    items: &[T],
    obs: &mut dyn crate::graph::Observer,
    f: impl Fn(&T, &mut dyn FnMut() -> f64) -> U + Sync + Send,
) -> Vec<U> {
    items
        .iter()
        .map(|item| f(item, &mut || obs.now_ms()))
        .collect()
}

/// The threads a [`map`] runs on.
pub fn threads() -> usize {
    #[cfg(feature = "threads")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "threads"))]
    {
        1
    }
}
