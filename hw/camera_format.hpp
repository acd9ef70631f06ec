// Which pixel format a V4L2 camera is asked for (`hardware.camera.pixel_format`), and the
// negotiation that asks for it. A UVC webcam offers its modes per format: uncompressed
// YUYV 4:2:2 (full-resolution luma, chroma halved along the row) and MJPEG (JPEG frames,
// 4:2:0 chroma in 8 x 8 blocks, quantised); at 1280 x 960 a USB 2.0 camera often gives
// YUYV only at a lower rate than MJPEG. The measurement prefers uncompressed frames
// (docs/roughness.md, "The stripe signal on MJPEG frames"), so `auto` asks for YUYV first.
//
// The negotiation runs through io::VideoCapture (OpenCV's V4L2 backend), so a scripted
// capture tests it (tests/hw/camera_format_test.cpp); listing what a device offers is a
// VIDIOC_ENUM_FMT ioctl on the node, used only to name the formats in an error.
#pragma once

#include <string>
#include <vector>

#include "core/base/choice.hpp"
#include "core/base/frame.hpp"

namespace roughscan::io {
class VideoCapture;
}

namespace roughscan::hw {

// auto: YUYV if the device gives it at the asked size and rate, else MJPEG if it gives that,
// else YUYV or MJPEG at whatever size and rate the device has, else the driver's own choice
// (reported); yuyv / mjpeg: that format or a CameraError naming the key.
enum class CameraFormatRequest { kAuto, kYuyv, kMjpeg };
inline constexpr core::ChoiceTable<CameraFormatRequest, 3> kCameraFormatRequestNames{
    {{CameraFormatRequest::kAuto, "auto"},
     {CameraFormatRequest::kYuyv, "yuyv"},
     {CameraFormatRequest::kMjpeg, "mjpeg"}}};
constexpr const auto& ChoiceNames(CameraFormatRequest) { return kCameraFormatRequestNames; }

// The FOURCC code of four letters ("YUYV" -> V4L2_PIX_FMT_YUYV), and back ('?' for a byte
// that is not printable).
int FourccCode(const char* letters);
std::string FourccLetters(int fourcc);

// The formats a V4L2 capture node lists (VIDIOC_ENUM_FMT), as FOURCC letters in the driver's
// order; empty when the node cannot be opened or lists none.
std::vector<std::string> ListV4l2Formats(const std::string& device_path);

// What was asked of the device, and what it gives.
struct CaptureMode {
  int width_px = 0;
  int height_px = 0;
  double fps = 0.0;
};
struct NegotiatedCapture {
  int fourcc = 0;  // as the driver reports it after the last set()
  core::PixelFormat pixel_format = core::PixelFormat::kRgb;
  CaptureMode mode;
};

// Asks an open capture for `request`, then for the size and the rate (in that order: V4L2
// drivers list sizes per format and rates per size), and reads each back. Appends to `report`
// one line for the format ("pixel format: asked yuyv, device gives YUYV (yuyv)"), one for
// the size and one for the rate. A mode counts as given when the size is the asked one and
// the rate at least 95 % of the asked one. yuyv / mjpeg: throws CameraError
// "hardware.camera.pixel_format: DEVICE refuses 'mjpeg' (it offers YUYV, GREY)" when the
// driver refuses the format or replaces it (`offered` is what the device lists,
// ListV4l2Formats; "none listed" when empty).
NegotiatedCapture NegotiateCaptureFormat(io::VideoCapture& capture, CameraFormatRequest request,
                                         const CaptureMode& asked, const std::string& device,
                                         const std::vector<std::string>& offered,
                                         std::vector<std::string>& report);

}  // namespace roughscan::hw
