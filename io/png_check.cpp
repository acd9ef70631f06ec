#include "io/png_check.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <vector>

namespace roughscan::io {

namespace {

// libpng's error callback: keep the message, jump back to the setjmp of the decode (never
// return, which would let libpng's default handler print it).
void KeepError(png_structp png, png_const_charp message) {
  auto* kept = static_cast<std::string*>(png_get_error_ptr(png));
  *kept = message != nullptr ? message : "unknown libpng error";
  png_longjmp(png, 1);
}

// Warnings (a bad ancillary chunk, an sRGB profile mismatch) are not refusals: dropped.
void DropWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// The decode, apart from the function that owns the C++ objects: only trivially
// destructible locals live between setjmp and a longjmp.
bool Decode(std::FILE* file, std::string& error, std::vector<png_byte>& row) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, KeepError, DropWarning);
  if (png == nullptr) {
    error = "cannot allocate the PNG decoder";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
    if (error.empty()) error = "cannot allocate the PNG decoder";
    return false;
  }
  // Header, then every row of every interlace pass, then the chunks after the image.
  png_init_io(png, file);
  png_read_info(png, info);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  row.resize(png_get_rowbytes(png, info));
  const png_uint_32 height = png_get_image_height(png, info);
  for (int p = 0; p < passes; ++p)
    for (png_uint_32 y = 0; y < height; ++y) png_read_row(png, row.data(), nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

std::string PngDecodeError(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return "";
  png_byte signature[8] = {};
  if (std::fread(signature, 1, sizeof signature, file.get()) != sizeof signature ||
      png_sig_cmp(signature, 0, sizeof signature) != 0)
    return "";
  std::rewind(file.get());
  std::string error;
  std::vector<png_byte> row;
  return Decode(file.get(), error, row) ? "" : error;
}

}  // namespace roughscan::io
