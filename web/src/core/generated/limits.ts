// Generated from rust-core/src/limits.rs: do not edit. To rewrite it:
// WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types

/** Bytes of one file (ASF, AMC, BVH, a path, a scene) the page reads at most. */
export const MAX_FILE_BYTES = 268435456;

/** Bytes of the files of one drop the page reads at most, together. */
export const MAX_DROP_BYTES = 536870912;
