// Version of the exporters library.
#include "quadparam/export/version.h"

namespace quadparam {
const char* export_version() { return "0.1.0"; }
} // namespace quadparam
