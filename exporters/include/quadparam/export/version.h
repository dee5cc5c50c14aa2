#pragma once
//! \file version.h
//! \brief Version string of the exporters library.
namespace quadparam {
//! "major.minor.patch"
const char* export_version();
} // namespace quadparam
