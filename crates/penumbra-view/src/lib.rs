//! `penumbra view`: a progressive render served to the browser. The page (HTML and
//! JavaScript built in, no network needed) shows small one-sample previews at once, then the
//! scene's canonical passes as they accumulate; it moves the camera, and saves the
//! accumulation bit for bit as `penumbra render` would write it.
//!
//! Threads: one accept loop, one per connection, one render thread ([`renderer`]). The
//! server binds 127.0.0.1 unless told otherwise and checks every request ([`guard`]).

mod backend;
pub mod controls;
mod frames;
pub mod guard;
pub mod http;
pub mod hub;
pub mod protocol;
pub mod renderer;
pub mod save;
mod server;
pub mod view_camera;
mod view_state;
pub mod watch;

use penumbra::denoise::Denoiser;
use penumbra::render::RenderOptions;
use penumbra::scene::Scene;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

pub use backend::ViewDevice;
pub use server::{MAX_CONNECTIONS, MAX_MESSAGE_BYTES};

/// How a viewer serves.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The address to bind (127.0.0.1 unless told otherwise).
    pub host: IpAddr,
    /// The port (0: any free one).
    pub port: u16,
    /// The scene file, beside which saves go (`None` for a scene built in code).
    pub scene_path: Option<PathBuf>,
    /// Where saves go instead (its extension gives the format).
    pub output: Option<PathBuf>,
    /// Threads, seed and samples per pixel of the render.
    pub render: RenderOptions,
    /// Small one-sample previews after each camera change (off: straight to the full passes,
    /// the naive restart that benchmarks compare with).
    pub previews: bool,
    /// Why no file is watched, shown on the page, for a viewer started without a
    /// [`watch::Reload`] (default: the scene was not read from files).
    pub unwatched: Option<String>,
    /// Whether pages on loopback addresses may show the viewer in a frame (a notebook's
    /// inline viewer); otherwise no page may frame it.
    pub embeddable: bool,
    /// Where it renders (default: the CPU).
    pub device: ViewDevice,
}

impl Default for ViewerOptions {
    fn default() -> Self {
        ViewerOptions {
            host: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 0,
            scene_path: None,
            output: None,
            render: RenderOptions::default(),
            previews: true,
            unwatched: None,
            embeddable: false,
            device: ViewDevice::Cpu,
        }
    }
}

/// A running viewer: stop it with [`Viewer::stop`] (dropping it stops it too).
pub struct Viewer {
    addr: SocketAddr,
    token: String,
    stop: Arc<AtomicBool>,
    cancel: Arc<AtomicBool>,
    hub: Arc<hub::Hub>,
    threads: Vec<JoinHandle<()>>,
}

impl Viewer {
    /// Binds, starts the render of `scene` and serves it.
    pub fn start(scene: Scene, options: ViewerOptions) -> std::io::Result<Viewer> {
        Viewer::start_watching(scene, options, None)
    }

    /// [`Viewer::start`], reloading the scene when one of `reload`'s files changes.
    pub fn start_watching(
        scene: Scene,
        options: ViewerOptions,
        reload: Option<watch::Reload>,
    ) -> std::io::Result<Viewer> {
        let listener = TcpListener::bind((options.host, options.port))?;
        let addr = listener.local_addr()?;
        let guard = guard::Guard::new(addr)?;
        let token = guard.token().to_string();
        let (tx, rx) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let cancel = Arc::new(AtomicBool::new(false));
        let hub = Arc::new(hub::Hub::default());
        let control = renderer::Control {
            commands: rx,
            cancel: cancel.clone(),
            stop: stop.clone(),
        };
        // Loaded once, before serving, so that every page knows at once whether it can
        // denoise (and why not).
        let denoiser = Denoiser::load().map_err(|e| e.to_string());
        let denoiser_missing = denoiser.as_ref().err().cloned();
        let unwatched = match reload {
            Some(_) => None,
            None => Some(options.unwatched.clone().unwrap_or_else(|| {
                "no file is watched: the scene was not read from files".to_string()
            })),
        };
        let setup = renderer::Setup {
            options: options.render.clone(),
            previews: options.previews,
            save: save::SaveTarget::new(options.scene_path.as_deref(), options.output.clone()),
            denoiser,
            reload,
            unwatched,
            device: options.device.clone(),
        };
        let render_hub = hub.clone();
        let render_thread = std::thread::Builder::new()
            .name("penumbra-view-render".into())
            .spawn(move || renderer::run(scene, setup, &render_hub, control))?;
        let shared = Arc::new(server::Shared {
            guard,
            denoiser_missing,
            embeddable: options.embeddable,
            hub: hub.clone(),
            commands: Mutex::new(tx),
            cancel: cancel.clone(),
            stop: stop.clone(),
            open: AtomicUsize::new(0),
        });
        let accept_thread = std::thread::Builder::new()
            .name("penumbra-view-accept".into())
            .spawn(move || server::accept_loop(listener, shared))?;
        Ok(Viewer {
            addr,
            token,
            stop,
            cancel,
            hub,
            threads: vec![render_thread, accept_thread],
        })
    }

    /// The address bound.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The token every request must carry.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// The page's URL, token included (a loopback address where bound to every interface).
    pub fn url(&self) -> String {
        let ip = match self.addr.ip() {
            ip if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
            ip => ip,
        };
        format!(
            "http://{}/?token={}",
            SocketAddr::new(ip, self.addr.port()),
            self.token
        )
    }

    /// Stops rendering and serving, and waits for the threads (pages are sent a close).
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        self.cancel.store(true, Ordering::SeqCst);
        self.hub.close();
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        self.shutdown();
    }
}
