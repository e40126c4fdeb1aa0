#pragma once
// Detects the analog-link corruption of a frame (the paper's
// §VI: 15–20 % of the frames of the real wireless video link are corrupt) so
// that no detection is taken from it.
//
// The cue: outside the mirror's image circle a catadioptric frame is black
// — in every clean frame, from any scene, on a real camera as in the
// simulator (the mirror's rim and its mount mask it). Every corruption the
// link makes puts picture or colour there:
// - tearing (the lower rows shifted sideways): picture in the black columns
//   beside the circle;
// - lost sync (the picture rolled vertically): the circle's rows no longer
//   line up with the black corners, so picture lands in them;
// - snow: bright specks everywhere, the black band too;
// - colour bleeding (chroma smeared sideways and amplified): the rim's
//   colour in the black band to its right.
// - line shifts (horizontal sync lost for a few lines, damage the renderer
//   does not make): a few rows' picture pushed sideways into the band.
// So the detector reads only the pixels at least rim_margin_px outside the
// image circle (precomputed once from the camera: where cv::omnidir's model
// gives no ray, or one above the mirror's max_elevation) and counts those
// that are not black: Y above black_luma_max, or a pair's chroma further
// than black_chroma_max (|U − 128| + |V − 128|) from grey. The frame is
// corrupt when more than max_picture_fraction of them are, or when more than
// max_row_run_px of them lie one after the other in one row (the line
// shifts, which hit too few rows for the fraction). A dropped frame never
// gets here (FrameDecoder gives kEmpty); nor does a JPEG cut short
// (FrameDecoder: kUndecodable). A frozen frame — the previous picture
// again — is clean to this detector: FrozenFrameDetector judges it.
// Measured (corrupt_frame_detector_test, on the renderer's frames): every
// kind above rejected, line shifts of 8–40 px in 1–3 bursts of 2–8 rows
// 99 %, salt noise (white specks on 0.5–3 % of the pixels) 97 % — the
// sparsest salt, under max_picture_fraction of the band and in runs of one
// or two specks, is not told from a clean frame — and no clean frame.
//
// Speed: the band is read 16 pairs at a time, a block all black (as in
// every clean frame) skipped after one vector test; the others are read
// pixel by pixel, so that the counts are exact.
//
// Limitation: a calibration whose image circle covers the whole frame
// leaves no black band to read: then every frame passes (HasReference()
// says so).
// Units: pixels [px], grey levels of 0..255.

#include <cstdint>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision {

struct CorruptFrameParams {
  int rim_margin_px = 4;               ///< [px] only pixels this far outside the circle are read (>= 0)
  int black_luma_max = 48;             ///< Y above this is picture (video black is 16) (0..255)
  /// |U−128| + |V−128| above this is colour (0..255). 6: the band of a clean
  /// frame is grey to the unit (0 pixels above 3, raw or JPEG), while colour
  /// bleeding on a JPEG frame keeps only ≈ 10 of its ≥ 21 there — a black
  /// pixel converted to BGR can only keep chroma that makes R, G or B
  /// positive, the rest is clipped (the bled band then has 5-25 % of its
  /// pixels above 6 and none above 12).
  int black_chroma_max = 6;
  double max_picture_fraction = 0.005; ///< of the band's pixels, in [0, 1)
  /// More picture pixels than this one after the other in one row of the
  /// band is corrupt too, whatever the fraction (0: no such rule). 3: a
  /// clean frame's band has no picture pixel at all (raw or JPEG quality
  /// 90, measured on the renderer's frames), while a few lines shifted
  /// sideways put their shift, less rim_margin_px, of picture in one row —
  /// far under the fraction when only a few lines are hit. A hot pixel
  /// (a run of one) does not trip it; a bright feature 4 px wide in the band
  /// (a mount screw in view) would, on every frame.
  int max_row_run_px = 3;
  int min_band_pixels = 1000;          ///< fewer band pixels than this: no reference (>= 1)
};

/// Why a frame was judged as it was.
enum class FrameProblem {
  kNone,                 ///< clean
  kMalformed,            ///< not the camera's size or not well-formed YUYV
  kPictureOutsideMirror, ///< the link corrupted it
};

struct FrameCheck {
  FrameProblem problem = FrameProblem::kNone;
  int picture_pixels = 0;  ///< band pixels that were not black
  int band_pixels = 0;     ///< band pixels read
  int longest_row_run = 0; ///< the most picture pixels one after the other in a row of the band
  bool rejected() const { return problem != FrameProblem::kNone; }
};

class CorruptFrameDetector {
 public:
  /// Throws std::invalid_argument naming the parameter when one is out of
  /// its range (and whatever CatadioptricCamera throws for `camera`).
  explicit CorruptFrameDetector(const config::CameraParams& camera, const CorruptFrameParams& params = {});

  /// Judges one frame. Pure: no state changes, so one detector may serve
  /// several threads.
  FrameCheck Check(const ImageView& image) const;

  /// Whether the frame has a black band to read (see the limitation above).
  bool HasReference() const { return has_reference_; }
  /// Pixels of the band.
  int BandPixels() const { return band_pixels_; }

 private:
  struct Span {
    int row;
    int pair_begin;  // first YUYV pair (pixel 2 * pair_begin)
    int pair_end;    // one past the last
  };

  config::CameraParams camera_;
  CorruptFrameParams params_;
  std::vector<Span> spans_;
  int band_pixels_ = 0;
  bool has_reference_ = false;
};

}  // namespace omniform::vision
