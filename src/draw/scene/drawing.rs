//! What a picture of a model draws in each pose ([`NetDrawing`]): the one
//! scene step behind every export's frames and every printed linkage
//! figure.

use crate::draw::scene::net::{NetFrame, NetLayout, NetOverlay, NetPose, build_network};
use crate::draw::scene::{self, Overlay, ViewOptions};
use crate::physics::network::Network;

/// What a picture draws in each pose ([`NetDrawing`]).
pub trait Drawing {
    /// A configuration.
    type Pose;
    /// The scene of `pose` with `overlays` and `caption`, for `view`,
    /// displacements multiplied by `scale`, at `aspect`.
    fn scene(
        &self,
        pose: &Self::Pose,
        overlays: &[Overlay<Self::Pose>],
        caption: &[String],
        view_scale_aspect: (&ViewOptions, f64, f64),
    ) -> scene::Scene;
}

/// A network with its layout.
#[derive(Debug, Clone)]
pub struct NetDrawing {
    /// The model.
    pub network: Network,
    /// Its layout.
    pub layout: NetLayout,
}

impl NetDrawing {
    /// `network` on its own layout ([`NetLayout::of`]).
    pub fn new(network: Network) -> NetDrawing {
        NetDrawing {
            layout: NetLayout::of(&network),
            network,
        }
    }
}

impl Drawing for NetDrawing {
    type Pose = NetPose;
    fn scene(
        &self,
        pose: &NetPose,
        overlays: &[NetOverlay],
        caption: &[String],
        (view, scale, aspect): (&ViewOptions, f64, f64),
    ) -> scene::Scene {
        build_network(&NetFrame {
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
