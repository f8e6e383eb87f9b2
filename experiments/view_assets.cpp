// The page's files, embedded byte for byte with the assembler's .incbin (no
// generated sources, no conversion step): CMake passes their paths
// (experiments/CMakeLists.txt) and rebuilds this file when one changes.
#include "experiments/view_assets.hpp"

#ifdef DUET_THREE_JS
#define DUET_INCBIN(name, path)                                                                    \
  __asm__(".section .rodata\n.balign 16\n.globl " #name "\n" #name ":\n.incbin \"" path "\"\n.globl " \
          #name "_end\n" #name "_end:\n.byte 0\n.previous\n");                                     \
  extern "C" const char name[];                                                                    \
  extern "C" const char name##_end[];

DUET_INCBIN(duet_asset_three_js, DUET_THREE_JS)
DUET_INCBIN(duet_asset_orbit_js, DUET_ORBIT_JS)
DUET_INCBIN(duet_asset_page_html, DUET_VIEW_ASSETS "/page.html")
DUET_INCBIN(duet_asset_viewer_css, DUET_VIEW_ASSETS "/viewer.css")
DUET_INCBIN(duet_asset_viewer_js, DUET_VIEW_ASSETS "/viewer.js")

namespace duet::view_assets {

namespace {
std::string_view span(const char* begin, const char* end) {
  return {begin, static_cast<std::size_t>(end - begin)};
}
}  // namespace

std::string_view three_js() { return span(duet_asset_three_js, duet_asset_three_js_end); }
std::string_view orbit_controls_js() { return span(duet_asset_orbit_js, duet_asset_orbit_js_end); }
std::string_view page_html() { return span(duet_asset_page_html, duet_asset_page_html_end); }
std::string_view viewer_css() { return span(duet_asset_viewer_css, duet_asset_viewer_css_end); }
std::string_view viewer_js() { return span(duet_asset_viewer_js, duet_asset_viewer_js_end); }
bool available() { return true; }

}  // namespace duet::view_assets
#else   // built with DUET_BUILD_VIEW=OFF
namespace duet::view_assets {
std::string_view three_js() { return {}; }
std::string_view orbit_controls_js() { return {}; }
std::string_view page_html() { return {}; }
std::string_view viewer_css() { return {}; }
std::string_view viewer_js() { return {}; }
bool available() { return false; }
}  // namespace duet::view_assets
#endif
