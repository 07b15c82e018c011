//! A safe, in-process host: owns the buffers a simulator would own (an avrSWAP array kept
//! across calls, the file and turbine names, a message buffer) and calls the exported
//! [`DISCON`](super::DISCON) through its C signature. The harness replays through this, so
//! it runs exactly the code a simulator runs.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};

/// Size of the avrSWAP array, as OpenFAST allocates it.
pub const SWAP_LEN: usize = 3300;

pub struct Host {
    swap: Vec<f32>,
    infile: CString,
    outname: Vec<u8>,
    msg: Vec<c_char>,
}

impl Host {
    /// A host that fills records 28, 49–51, 61 and 129 as OpenFAST does.
    pub fn new(config: &str, outname: &str) -> Result<Host, String> {
        let infile =
            CString::new(config).map_err(|_| "config path contains a NUL byte".to_string())?;
        let outname = CString::new(outname)
            .map_err(|_| "turbine name contains a NUL byte".to_string())?
            .into_bytes_with_nul();
        let mut h = Host {
            swap: vec![0.0; SWAP_LEN],
            infile,
            outname,
            msg: vec![0; 8197],
        };
        h.swap[28 - 1] = 1.0;
        h.swap[49 - 1] = h.msg.len() as f32;
        h.swap[50 - 1] = (config.len() + 1) as f32;
        h.swap[51 - 1] = h.outname.len() as f32;
        h.swap[61 - 1] = 3.0;
        h.swap[129 - 1] = SWAP_LEN as f32;
        Ok(h)
    }

    /// Record `n` (1-based).
    pub fn get(&self, n: usize) -> f32 {
        self.swap[n - 1]
    }

    /// Set record `n` (1-based).
    pub fn set(&mut self, n: usize, v: f32) {
        self.swap[n - 1] = v;
    }

    /// Call DISCON; returns aviFAIL and the message.
    pub fn call(&mut self) -> (i32, String) {
        let mut fail: c_int = 0;
        self.msg[0] = 0;
        // SAFETY: every buffer is owned here and valid for the sizes announced in records
        // 49–51 and 129; DISCON keeps no pointer after it returns.
        unsafe {
            super::DISCON(
                self.swap.as_mut_ptr(),
                &mut fail,
                self.infile.as_ptr(),
                self.outname.as_mut_ptr().cast(),
                self.msg.as_mut_ptr(),
            );
        }
        // SAFETY: DISCON NUL-terminates within the buffer (or leaves our NUL at byte 0).
        let text = unsafe { CStr::from_ptr(self.msg.as_ptr()) }
            .to_string_lossy()
            .into_owned();
        (fail, text)
    }
}
