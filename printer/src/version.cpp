#include "printer/version.h"

namespace rolypoly::printer {

const char* library_name() { return "rolypoly-printer"; }

}  // namespace rolypoly::printer
