//! What a picture of a model draws in each pose ([`ModelDrawing`]): the one
//! scene step behind every export's frames and every printed linkage
//! figure.

use crate::draw::scene::layout::{Frame, Layout, Pose, build};
use crate::draw::scene::{self, Overlay, ViewOptions};
use crate::physics::network::Network;

/// A network with its layout.
#[derive(Debug, Clone)]
pub struct ModelDrawing {
    /// The model.
    pub network: Network,
    /// Its layout.
    pub layout: Layout,
}

impl ModelDrawing {
    /// `network` on its own layout ([`Layout::of`]).
    pub fn new(network: Network) -> ModelDrawing {
        ModelDrawing {
            layout: Layout::of(&network),
            network,
        }
    }
}

impl ModelDrawing {
    /// The scene of `pose` with `overlays` and `caption`, for `view`,
    /// displacements multiplied by `scale`, at `aspect`.
    pub fn scene(
        &self,
        pose: &Pose,
        overlays: &[Overlay<Pose>],
        caption: &[String],
        (view, scale, aspect): (&ViewOptions, f64, f64),
    ) -> scene::Scene {
        build(&Frame {
            network: &self.network,
            layout: &self.layout,
            pose,
            scale,
            overlays,
            caption,
            view,
            aspect,
        })
    }
}
