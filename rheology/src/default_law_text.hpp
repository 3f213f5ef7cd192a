#pragma once
// The text of the built-in default law file (generated into default_law.cpp at build time).

namespace vibrheo::rheology::detail {

/// The law file's JSON text, as committed under data/ when the library was built.
const char* default_law_text();
/// Where it came from, relative to the source tree (e.g. "data/reference-law.json").
const char* default_law_path();
/// The reference temperature law's JSON text and where it came from (data/reference-temperature-law.json).
const char* default_temperature_law_text();
const char* default_temperature_law_path();

}  // namespace vibrheo::rheology::detail
