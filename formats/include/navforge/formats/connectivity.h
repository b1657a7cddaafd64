#pragma once
// Matterport3D connectivity JSON (docs/formats.md): one object per viewpoint with image_id,
// pose (row-major 4x4, skybox frame -> world, z up), included, visible[N], unobstructed[N],
// height. Graphs built from meshes are written in the same format.
#include <array>
#include <string>
#include <vector>

namespace navforge {

struct Viewpoint {
  std::string image_id;
  std::array<double, 16> pose{};
  bool included = true;
  std::vector<bool> visible, unobstructed;
  double height = 0;
  std::array<double, 3> position() const { return {pose[3], pose[7], pose[11]}; }
};

struct Connectivity {
  std::string scan;
  std::vector<Viewpoint> viewpoints;
};

// Validates every field, that ids are unique, that every array has one entry per viewpoint
// and that `unobstructed` is symmetric. InputError names the file and the viewpoint.
Connectivity read_connectivity(const std::string& file, const std::string& scan);
Connectivity parse_connectivity(const std::string& text, const std::string& file, const std::string& scan);
// The careful parser alone (parse_connectivity tries a fast one first): for the fuzzer, which
// checks that both read every file the same way.
Connectivity parse_connectivity_careful(const std::string& text, const std::string& file, const std::string& scan);
std::string connectivity_to_json(const Connectivity& c);
void write_connectivity(const std::string& file, const Connectivity& c);

// <dir>/<scan>_connectivity.json
std::string connectivity_file(const std::string& dir, const std::string& scan);
// The scans of a connectivity folder: scans.txt when present, else every *_connectivity.json,
// sorted.
std::vector<std::string> list_scans(const std::string& dir);
// One scan id per line; blank lines and '#' comments ignored.
std::vector<std::string> read_scan_list(const std::string& file);
// The scans a stage works on, as every tool's --scans/--scans-file/--exclude-scans(-file) mean
// them: the comma-separated `scans` plus those in `scans_file`, or if both are empty every scan
// of the folder; minus the excluded ones; duplicates dropped, order kept. InputError if none is left.
std::vector<std::string> select_scans(const std::string& dir, const std::string& scans, const std::string& scans_file,
                                      const std::string& excluded = "", const std::string& excluded_file = "");
// "a,b,,c" -> {a, b, c}
std::vector<std::string> split_commas(const std::string& s);

}  // namespace navforge
