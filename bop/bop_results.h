#pragma once
// BOP19 results files: CSV with the header "scene_id,im_id,obj_id,score,R,t,time", R as 9 and t as
// 3 space-separated numbers (row-major, mm), and one running time (seconds) per image, repeated on
// each of the image's rows (-1 when unknown). Files are named METHOD_DATASET-SPLIT.csv, where METHOD
// has no '_' (the toolkit also accepts a SPLIT-TYPE after SPLIT and any suffix after a further '_').
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "render/camera.h"

namespace rag6d::bop {

struct PoseEstimate {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  double score = 0;
  Pose pose;
  double time = -1;  // seconds for the whole image; -1 = unknown
};

// What a results file is checked against while it is read; empty members check nothing.
struct ResultsCheck {
  std::set<int> obj_ids;                                   // the dataset's objects
  std::function<bool(int scene_id, int im_id)> has_image;  // whether the split has that image
};

// Reads a results file. Errors name the file and line: a wrong header, a malformed row, an object
// or image the dataset does not have (with `check`), or an image whose rows disagree on the time by
// more than 1 ms (the toolkit's tolerance).
std::vector<PoseEstimate> read_results(const std::string& path, const ResultsCheck& check = {});

// Checks estimates made in memory (e.g. arrays from Python) as read_results checks a file's rows;
// errors name `source` and the estimate's index.
void check_estimates(const std::vector<PoseEstimate>& estimates, const ResultsCheck& check, const std::string& source);

// Writes a results file (atomically). Throws when the estimates of one image disagree on the time.
void write_results(const std::string& path, const std::vector<PoseEstimate>& estimates);

// Mean over images (in order of first appearance) of the per-image time, as the toolkit reports
// bop19_average_time_per_image; -1 when some time is unknown (< 0).
double average_time_per_image(const std::vector<PoseEstimate>& estimates);

struct ResultsName {
  std::string method, dataset, split, split_type;  // split_type empty when absent
};

// Splits a results file name (with or without folders and .csv) into its parts; throws naming the
// file when it does not follow METHOD_DATASET-SPLIT.
ResultsName parse_results_filename(const std::string& path);
// "METHOD_DATASET-SPLIT.csv"; throws when METHOD contains '_' or a part is empty or malformed.
std::string results_filename(const std::string& method, const std::string& dataset, const std::string& split);

}  // namespace rag6d::bop
