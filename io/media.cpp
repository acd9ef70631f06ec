#include "io/media.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace roughscan::io {

namespace {

namespace fs = std::filesystem;

std::atomic<Media*> g_media{nullptr};
std::mutex g_load_mutex;

// The places media() tries, in order (media.hpp).
std::vector<std::string> Candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("ROUGHSCAN_MEDIA_MODULE"); env != nullptr && *env != '\0') {
    paths.emplace_back(env);
    return paths;  // named explicitly: nothing else stands in for it
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path().parent_path() / ROUGHSCAN_MEDIA_RELATIVE).string());
  paths.emplace_back(ROUGHSCAN_MEDIA_BUILD_PATH);
  paths.emplace_back(ROUGHSCAN_MEDIA_INSTALL_PATH);
  return paths;
}

Media* Load() {
  std::string tried;
  for (const std::string& path : Candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path + " (missing)";
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();
      tried += (tried.empty() ? "" : ", ") + path + " (" + (why ? why : "dlopen failed") + ")";
      continue;
    }
    using Entry = Media* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, "roughscan_media_module"));
    if (entry == nullptr) {
      tried += (tried.empty() ? "" : ", ") + path + " (not roughscan's media module)";
      ::dlclose(handle);
      continue;
    }
    return entry();  // the handle stays open for the process's life
  }
  throw std::runtime_error(
      "cannot load roughscan's image and video module libroughscan_media.so (tried " + tried +
      "); reinstall roughscan or set ROUGHSCAN_MEDIA_MODULE to the file");
}

}  // namespace

Media& media() {
  if (Media* m = g_media.load(std::memory_order_acquire)) return *m;
  std::lock_guard<std::mutex> lock(g_load_mutex);
  if (Media* m = g_media.load(std::memory_order_relaxed)) return *m;
  Media* m = Load();
  g_media.store(m, std::memory_order_release);
  return *m;
}

bool MediaLoaded() { return g_media.load(std::memory_order_acquire) != nullptr; }

}  // namespace roughscan::io
