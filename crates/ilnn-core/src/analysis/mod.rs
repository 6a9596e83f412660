//! The linear analysis of the learning loop, before and beside a run: the sample-rate margin
//! ([`margin`]: of the hand model, and of a general sampled loop such as the plant's own), the
//! automatic gains ([`auto_gains`], [`plant_gains`]), the plant's own linearised period ([`linearise`]), the
//! motion's frequency band ([`motion_band`]), the loop model's own trials ([`lifted`]) and what validated
//! ILNN settings imply for a plant's margin ([`ilnn_margin`]). The method never imports this layer.

pub mod auto_gains;
pub mod ilnn_margin;
pub mod lifted;
pub mod linearise;
pub mod margin;
pub mod motion_band;
pub mod plant_gains;
