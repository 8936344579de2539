#include "review/prompt_preview.h"

#include "detect/multi_view_segmenter.h"

namespace hocap::review {

PromptPreview previewPromptMasks(const io::Sequence& seq, const pipeline::PromptSet& prompts, int frame, const std::vector<double>& radii, int threads) {
  PromptPreview preview;
  preview.frame = frame;
  const int V = static_cast<int>(seq.realsense.size());
  preview.labels.resize(static_cast<std::size_t>(V));
  preview.seeds.resize(static_cast<std::size_t>(V));
  std::vector<pipeline::ObjectPrompt> here;
  for (auto& p : pipeline::objectPrompts(seq, prompts))
    if (p.frame == frame) here.push_back(std::move(p));
  if (here.empty()) return preview;
  std::vector<int> used;
  std::vector<geometry::PinholeCamera> cameras;
  for (int v = 0; v < V; ++v)
    if (seq.realsense[static_cast<std::size_t>(v)].world_from_cam) used.push_back(v), cameras.push_back(pipeline::pinhole(seq.realsense[static_cast<std::size_t>(v)]));
  std::vector<pipeline::FrameFailure> failures;
  const auto images = pipeline::readSegmenterFrame(seq, here, used, frame, threads, failures);
  detect::MultiViewSegmenter segmenter(cameras, static_cast<int>(seq.objects.size()), {}, radii);
  segmenter.step(images, threads);
  for (const auto& f : failures) preview.problems.push_back(f.reason);
  for (std::size_t i = 0; i < used.size(); ++i) {
    preview.seeds[static_cast<std::size_t>(used[i])] = images.seeds[i];
    if (!segmenter.error(static_cast<int>(i)).empty()) preview.problems.push_back(seq.realsense[static_cast<std::size_t>(used[i])].serial + ": " + segmenter.error(static_cast<int>(i)));
    if (segmenter.segmented(static_cast<int>(i))) preview.labels[static_cast<std::size_t>(used[i])] = segmenter.labels(static_cast<int>(i)).clone();
  }
  return preview;
}

}  // namespace hocap::review
