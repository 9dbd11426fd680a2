#pragma once

namespace rolypoly::printer {

const char* library_name();

}  // namespace rolypoly::printer
