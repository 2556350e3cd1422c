#pragma once
// Looks up a data file compiled into the library (models/, tasks/, circuits/).
#include <string>
#include <string_view>

namespace ncp::env {

// The contents of the compiled-in file `path` (e.g. "models/invpend-roboschool.xml");
// throws ncp::Error naming the path when it is not compiled in.
std::string_view embedded_text(std::string_view path);

}  // namespace ncp::env
