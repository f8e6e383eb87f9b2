// The files a duet view page embeds, compiled into the tool (view_assets.cpp):
// three.js r111 and its OrbitControls from Debian's libjs-three, and the
// viewer's page, style and script from experiments/view/.
#pragma once

#include <string_view>

namespace duet::view_assets {

/// Whether the tool was built with the viewer (CMake option DUET_BUILD_VIEW);
/// without it every file below is empty.
bool available();

std::string_view three_js();
std::string_view orbit_controls_js();
std::string_view page_html();
std::string_view viewer_css();
std::string_view viewer_js();

}  // namespace duet::view_assets
