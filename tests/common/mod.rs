//! Shared helpers for the integration tests: fixture readers and a thin wrapper of the crate's
//! in-process host, which calls the exported symbol exactly as a C host would.
#![allow(dead_code)]

use std::os::raw::c_int;
use std::path::{Path, PathBuf};
use std::process::Command;

pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(rel)
}

pub use hydropitch::tools::harness::Table;

/// Read a CSV fixture (optionally gzipped) through the harness's one table reader.
pub fn read_table(path: &Path) -> Table {
    Table::read(path).unwrap_or_else(|e| panic!("{e}"))
}

/// One turbine as a host drives it: the crate's one in-process host
/// ([`hydropitch::ffi::host::Host`], whose buffers are public for boundary tests), with the
/// tests' argument order and a one-line call.
pub struct Host(pub hydropitch::ffi::host::Host);

impl std::ops::Deref for Host {
    type Target = hydropitch::ffi::host::Host;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::ops::DerefMut for Host {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}

impl Host {
    /// `openfast_records`: fill records 28, 49–51 and 129 as OpenFAST does (false: only what
    /// SIMA's wrapper fills).
    pub fn new(outname: &str, infile: &str, openfast_records: bool) -> Host {
        use hydropitch::ffi::host::Records;
        let records = if openfast_records {
            Records::OpenFast
        } else {
            Records::Sima
        };
        Host(hydropitch::ffi::host::Host::with_records(infile, outname, records).unwrap())
    }
    /// One call with the given status, time, DT, generator speed and measured pitch.
    pub fn call(
        &mut self,
        status: i32,
        time_s: f32,
        dt_s: f32,
        gen_speed: f32,
        pitch: [f32; 3],
    ) -> c_int {
        self.0.set_inputs(status, time_s, dt_s, gen_speed, pitch);
        self.0.raw_call()
    }
    pub fn pitch_demands(&self) -> [f32; 3] {
        self.0.pitch_demands_rad()
    }
}

/// Write a config file into a fresh temporary directory and return its path.
pub fn config_file(tag: &str, json: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydropitch-test-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("hydropitch.json");
    std::fs::write(&p, json).unwrap();
    p
}

/// The 500-s command fixture (`fixtures/hydraulic/cmd_500s.csv.gz`), read once per test binary.
pub fn cmd_500s() -> &'static [hydropitch::tools::harness::CommandRow] {
    static C: std::sync::OnceLock<Vec<hydropitch::tools::harness::CommandRow>> =
        std::sync::OnceLock::new();
    C.get_or_init(|| {
        hydropitch::tools::harness::read_commands(&fixture("hydraulic/cmd_500s.csv.gz")).unwrap()
    })
}

/// Resolve a config text that must select the hydraulic actuator: its parameters and faults.
pub fn hydraulic_setup(
    json: &str,
) -> (
    Box<hydropitch::model::actuator::HydraulicParams>,
    hydropitch::model::faults::FaultSet,
) {
    let f = Path::new("test.json");
    let r = hydropitch::config::Config::from_json(json, f)
        .unwrap()
        .resolve(f)
        .unwrap();
    let hydropitch::config::ActuatorSetup::Hydraulic(p) = r.actuator else {
        panic!("the config must select the hydraulic actuator")
    };
    (p, r.faults)
}

/// `n` bytes that end exactly where a `PROT_NONE` page begins: any access at or past the end
/// kills the process (SIGSEGV), so a test that survives has touched nothing beyond.
#[cfg(unix)]
pub struct Guarded {
    map: *mut libc::c_void,
    map_len: usize,
    pub ptr: *mut u8,
    pub len: usize,
}

#[cfg(unix)]
impl Guarded {
    pub fn new(len: usize) -> Guarded {
        // SAFETY: sysconf has no preconditions.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as usize;
        let body = len.div_ceil(page).max(1) * page;
        let map_len = body + page;
        // SAFETY: an anonymous private mapping; checked below.
        let map = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                map_len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        assert_ne!(map, libc::MAP_FAILED);
        // SAFETY: the last page lies inside the mapping just made.
        let guard = unsafe { map.cast::<u8>().add(body) };
        assert_eq!(
            unsafe { libc::mprotect(guard.cast(), page, libc::PROT_NONE) },
            0
        );
        // SAFETY: body >= len, so ptr..ptr+len lies in the writable part.
        let ptr = unsafe { guard.sub(len) };
        Guarded {
            map,
            map_len,
            ptr,
            len,
        }
    }
    /// The first `len / 4` floats as an avrSWAP array.
    pub fn floats(&mut self) -> &mut [f32] {
        assert_eq!(self.ptr as usize % 4, 0);
        // SAFETY: len bytes are mapped read-write; the page is 4-aligned and so is ptr.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.cast(), self.len / 4) }
    }
}

#[cfg(unix)]
impl Drop for Guarded {
    fn drop(&mut self) {
        // SAFETY: the mapping made in new().
        unsafe { libc::munmap(self.map, self.map_len) };
    }
}

/// A file of `docs/`.
pub fn doc(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The cells of the Markdown table row of `text` whose first cell is `first`.
pub fn doc_row(text: &str, first: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect::<Vec<_>>()
        })
        .find(|c| c[0] == first)
        .unwrap_or_else(|| panic!("no table row `{first}`"))
}

/// The first number printed in `cell` and its resolution (one unit of its last digit).
pub fn doc_number(cell: &str) -> (f64, f64) {
    let s: String = cell
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    let s = s.trim_end_matches('.');
    let v = s
        .parse::<f64>()
        .unwrap_or_else(|_| panic!("no number in `{cell}`"));
    let decimals = s.split('.').nth(1).map_or(0, str::len);
    (v, 10f64.powi(-(decimals as i32)))
}

/// The cdylib, as a host loads it. `cargo test` builds only the rlib, so build the library
/// target here (same profile as this test binary; cargo's lock is free while tests run) and
/// take the path cargo reports.
pub fn cdylib() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let exe = std::env::current_exe().unwrap();
    // target/<profile>/deps/<test> -> the target dir and profile this test was built with.
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    let target_dir = profile_dir.parent().unwrap();
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "--lib", "--message-format=json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("CARGO_TARGET_DIR", target_dir);
    if profile_dir.file_name().is_some_and(|n| n == "release") {
        cmd.arg("--release");
    }
    let out = cmd.output().expect("cargo build --lib");
    assert!(
        out.status.success(),
        "cargo build --lib failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let ext = if cfg!(target_os = "macos") {
        ".dylib\""
    } else {
        ".so\""
    };
    for line in text
        .lines()
        .filter(|l| l.contains("\"compiler-artifact\"") && l.contains("cdylib"))
    {
        // The filenames array of the artifact message; take the shared library.
        if let Some(end) = line.find(ext) {
            let start = line[..end].rfind('"').unwrap() + 1;
            let p = PathBuf::from(&line[start..end + ext.len() - 1]);
            assert!(p.exists(), "{} not built", p.display());
            return p;
        }
    }
    panic!("cargo reported no cdylib artifact:\n{text}");
}
