#include "strata/cli/merge_command.h"

#include <fmt/core.h>

#include "strata/cli/cli.h"
#include "strata/cli/output_path.h"
#include "strata/driver/sample_merge.h"
#include "strata/image/image.h"

namespace strata {

CLI::App* addMergeCommand(CLI::App& app, MergeArgs& args) {
  CLI::App* merge = app.add_subcommand(
      "merge",
      "combine the partial renders of 'strata render --sample-range' (EXRs of one render whose "
      "ranges cover all its samples) into the whole render: means weighted by sample counts, "
      "variances combined exactly (Chan et al.)");
  merge->add_option("parts", args.parts, "the partial renders (.exr)")->required();
  merge
      ->add_option("-o,--output", args.outputs,
                   "output image, by extension: .exr (with the variance layer and the render's "
                   "metadata), .png, .pfm; repeat for several")
      ->required();
  merge->add_flag("-q,--quiet", args.quiet, "no summary line");
  return merge;
}

int mergeCommand(const MergeArgs& args) {
  for (const std::string& out : args.outputs) checkOutputPath(out, kImageExtensions);
  std::vector<PartialRender> parts;
  for (const std::string& path : args.parts) parts.push_back({path, readExr(path)});
  const Image merged = mergePartialRenders(parts);
  for (const std::string& out : args.outputs) writeImage(merged, out);
  if (!args.quiet) {
    std::string outs;
    for (const std::string& out : args.outputs) outs += (outs.empty() ? "" : ", ") + out;
    fmt::print("merged {} partial renders, {}x{}, {} spp -> {}\n", parts.size(), merged.width,
               merged.height, std::get<int>(merged.metadata.at("spp")), outs);
  }
  return kExitOk;
}

}  // namespace strata
