// The gallery of an evaluated run, for a report page: per affordance the best, the median and the worst frame by
// its weighted F-measure, each as input | prediction | ground truth (eval/report.h: render_strip).
//
//   DIR/eval/gallery.json       {"format": "affctx-gallery-1",
//                                "entries": [{"affordance": "grasp", "pick": "best" | "median" | "worst",
//                                             "image": "<id>", "fmeasure": x, "file": "gallery/<id>.jpg"}, ...]}
//                               in affordance order, then best, median, worst; an affordance without a scored
//                               frame has no entries
//   DIR/eval/gallery/<id>.jpg   one strip per chosen frame (a frame chosen several times has one file)
//
// Ranked runs are picked by the weighted F-measure too (the ranked one is not shown).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "eval/protocol.h"

namespace affctx::eval {

struct GalleryPick {
  int affordance = 0;  // index a - 1, as in AffordanceScores
  std::string pick;    // "best", "median" or "worst"
  size_t frame = 0;    // index into the scores given to pick_gallery
  double fmeasure = 0;
};

// For each affordance with at least one score, in affordance order: best, median, worst of the frames that have
// a score for it, ordered ascending by (score, frame index): worst is the first, median the element at (n - 1) / 2,
// best the last (so of equal scores the earliest frame is the worse one). With one frame all three are that frame.
std::vector<GalleryPick> pick_gallery(const std::vector<ImageScores>& scores);

// The frames the picks name, each once, ascending.
std::vector<size_t> gallery_frames(const std::vector<GalleryPick>& picks);

// Writes eval_dir/gallery/ and then eval_dir/gallery.json for the picks; scores gives the frames' ids, strips the
// picture of every frame of gallery_frames(picks) (render_strip), saved as JPEG of quality 90. The folder is
// filled beside the old one and then put in its place, so it never holds files of an earlier gallery. Returns
// gallery.json's content. Throws std::invalid_argument for a pick outside scores or a frame without a picture.
nlohmann::json write_gallery(const std::filesystem::path& eval_dir, const std::vector<GalleryPick>& picks,
                             const std::vector<ImageScores>& scores, const std::map<size_t, cv::Mat>& strips);

// Removes eval_dir/gallery.json and eval_dir/gallery/ (an evaluation without a gallery leaves none of an earlier
// one); returns whether there was one.
bool remove_gallery(const std::filesystem::path& eval_dir);

}  // namespace affctx::eval
