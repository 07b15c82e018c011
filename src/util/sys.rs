//! The two system calls the library makes outside the C boundary, each in a safe wrapper:
//! `fallocate` (the log reserves file room ahead of its writes) and `flock` (the campaign's
//! TurbSim box cache locks a box across processes). This module and `ffi/` are the only
//! places with `unsafe` (apart from the detector's SSE2 lanes, `model/detect/lanes.rs`).
#![allow(unsafe_code)]

/// `fallocate(FALLOC_FL_KEEP_SIZE)` on `file` for bytes `from..from + len`: the file system
/// allocates the blocks at once, the length does not change. False on any error (a file
/// system without it, a pipe, `/dev/null`, a full disk) or when an offset does not fit.
#[cfg(target_os = "linux")]
pub(crate) fn fallocate_keep_size(file: &std::fs::File, from: u64, len: u64) -> bool {
    use std::os::fd::AsRawFd;
    let (Ok(from), Ok(len)) = (libc::off_t::try_from(from), libc::off_t::try_from(len)) else {
        return false;
    };
    // SAFETY: the descriptor is this open file's; fallocate reads no memory of ours.
    unsafe { libc::fallocate(file.as_raw_fd(), libc::FALLOC_FL_KEEP_SIZE, from, len) == 0 }
}

/// An exclusive `flock` on `f`, waiting for it (retried on EINTR). Released when the
/// descriptor closes (the `File` dropped). Without `flock` (not unix), a no-op.
#[cfg(unix)]
#[cfg_attr(not(feature = "tools"), allow(dead_code))]
pub(crate) fn flock_exclusive(f: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::io::AsRawFd;
    loop {
        // SAFETY: flock on a file descriptor this `File` owns and keeps open; no memory is
        // passed. The lock is released when the descriptor is closed (the `File` dropped).
        let r = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX) };
        if r == 0 {
            return Ok(());
        }
        let e = std::io::Error::last_os_error();
        if e.kind() != std::io::ErrorKind::Interrupted {
            return Err(e);
        }
    }
}

/// Without `flock`: nothing to lock with; the in-process mutex alone serialises.
#[cfg(not(unix))]
#[cfg_attr(not(feature = "tools"), allow(dead_code))]
pub(crate) fn flock_exclusive(_f: &std::fs::File) -> std::io::Result<()> {
    Ok(())
}
