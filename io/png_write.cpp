#include "io/png_write.hpp"

#include <png.h>

#include <stdexcept>

namespace roughscan::io {

namespace {

// libpng's callbacks for an in-memory write: append, nothing to flush; errors jump back
// to EncodeRows' setjmp with the message kept.
void AppendBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}
void NoFlush(png_structp) {}
void KeepWriteError(png_structp png, png_const_charp message) {
  auto* kept = static_cast<std::string*>(png_get_error_ptr(png));
  *kept = message != nullptr ? message : "unknown libpng error";
  png_longjmp(png, 1);
}
void DropWriteWarning(png_structp, png_const_charp) {}

// The encode, apart from the caller's C++ objects (only trivially destructible locals
// between setjmp and a longjmp).
bool EncodeRows(const cv::Mat& image, int colour_type, bool bgr, std::vector<unsigned char>& out,
                std::string& error) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, KeepWriteError, DropWriteWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &out, AppendBytes, NoFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               8, colour_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  if (bgr) png_set_bgr(png);
  for (int r = 0; r < image.rows; ++r)
    png_write_row(png, const_cast<png_bytep>(image.ptr<png_byte>(r)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<unsigned char> EncodePng(const cv::Mat& image) {
  int colour_type = 0;
  switch (image.type()) {
    case CV_8UC1:
      colour_type = PNG_COLOR_TYPE_GRAY;
      break;
    case CV_8UC3:
      colour_type = PNG_COLOR_TYPE_RGB;
      break;
    case CV_8UC4:
      colour_type = PNG_COLOR_TYPE_RGBA;
      break;
    default:
      throw std::invalid_argument("EncodePng: image must be 8-bit with 1, 3 or 4 channels");
  }
  if (image.empty()) throw std::invalid_argument("EncodePng: image is empty");
  std::vector<unsigned char> out;
  std::string error;
  if (!EncodeRows(image, colour_type, image.channels() > 1, out, error))
    throw std::runtime_error("PNG encoder: " + (error.empty() ? "out of memory" : error));
  return out;
}

}  // namespace roughscan::io
