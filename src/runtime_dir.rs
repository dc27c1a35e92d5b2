//! Keeps the Vulkan loader's start-up noise off the user's terminal.
//!
//! On a machine without `XDG_RUNTIME_DIR` (a container, a CI job, `ssh`
//! without a login session) every command that creates a wgpu instance
//! printed `error: XDG_RUNTIME_DIR is invalid or not set in the
//! environment.` twice, and then succeeded. The line comes from
//! libwayland-client: Mesa's implicit Vulkan layer
//! `VK_LAYER_MESA_device_select` calls `wl_display_connect` inside
//! `vkEnumeratePhysicalDevices` to find the compositor's GPU, because wgpu
//! enables `VK_KHR_wayland_surface` whenever the driver offers it (it does
//! so even for an instance without a display handle, and its public API
//! has no way to leave it out). What would silence it in-process is a
//! changed environment (`XDG_RUNTIME_DIR`, or `NODEVICE_SELECT` to skip the
//! layer) before the instance is made, but `std::env::set_var` is unsafe in
//! edition 2024 and the workspace forbids unsafe code; redirecting stderr
//! around the call needs unsafe `dup2` as well.
//!
//! So a command that draws (every `handarm-headless` command that renders,
//! and the explorer), started without a valid `XDG_RUNTIME_DIR`, runs
//! itself again as a child with a private, empty runtime directory
//! (mode 0700, removed afterwards) and passes the child's exit status on.
//! libwayland then finds no compositor socket there and returns quietly;
//! the layer falls back to its other ways of choosing a device, as it does
//! on any machine without Wayland. Standard streams are inherited, so
//! output, errors and the progress bar are the child's, unchanged.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Reruns this command with a private `XDG_RUNTIME_DIR` if it has none (or
/// an invalid one: libwayland wants an absolute path). Returns the child's
/// exit code, or `None` to go on in this process: the variable is fine, or
/// the child could not be started (then the noise is the only harm).
pub fn rerun_with_private_dir() -> Option<ExitCode> {
    let valid = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| Path::new(&v).is_absolute());
    if valid || !cfg!(unix) {
        return None;
    }
    let exe = std::env::current_exe().ok()?;
    let dir = PrivateDir::create()?;
    let status = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env("XDG_RUNTIME_DIR", &dir.0)
        .status()
        .ok()?;
    Some(exit_code(&status))
}

/// The child's exit code; a child killed by a signal exits 128 + signal, as
/// a shell reports it.
fn exit_code(status: &std::process::ExitStatus) -> ExitCode {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            return ExitCode::from((128 + signal).clamp(0, 255) as u8);
        }
    }
    ExitCode::from(status.code().unwrap_or(1).clamp(0, 255) as u8)
}

/// An empty directory only this user can enter, deleted on drop.
struct PrivateDir(PathBuf);

impl PrivateDir {
    fn create() -> Option<PrivateDir> {
        let path = std::env::temp_dir().join(format!("handarm-runtime-{}", std::process::id()));
        let mut builder = std::fs::DirBuilder::new();
        #[cfg(unix)]
        {
            use std::os::unix::fs::DirBuilderExt;
            // What the XDG base directory specification asks of a runtime
            // directory.
            builder.mode(0o700);
        }
        builder.create(&path).ok()?;
        Some(PrivateDir(path))
    }
}

impl Drop for PrivateDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}
