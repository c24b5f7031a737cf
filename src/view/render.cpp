// render_figure: the page or the strip, composed as the command line does.
#include <kinoatlas/core/error.hpp>
#include <kinoatlas/view/figures.hpp>

namespace kinoatlas {

std::string render_figure(const Problem& problem, const Trajectory& trajectory, const PlannerStats* stats,
                          const std::string& extension, const RenderSettings& settings) {
  if (extension != ".html" && extension != ".svg")
    throw InputError("", 0, "extension", "'" + extension + "': .html (page) or .svg (strip)");
  if (!(settings.frames >= 1 && settings.frames <= 100)) throw InputError("", 0, "frames", "must be 1 to 100");
  if (!(settings.samples >= 1000 && settings.samples <= 2000000))
    throw InputError("", 0, "samples", "must be 1000 to 2000000");
  if (!problem.model.end_effector)
    throw InputError(problem.model.source, 0, "end_effector",
                     "render draws the end effector's workspace: name one in the model file");
  MotionFigures motion = describe_motion(problem, trajectory);
  if (settings.beside) add_beside(motion, describe_motion(problem, *settings.beside));
  if (problem.model.spatial) {  // no workspace in space (yet): the scene and the strip
    if (extension == ".svg") return render_spatial_strip_svg(problem, motion, settings.frames);
    return render_spatial_page_html(problem, trajectory, stats, motion, check_trajectory(problem, trajectory));
  }
  const ReachableRegion workspace = compute_reachable_region(problem.model, region_settings_for(settings.samples));
  if (extension == ".svg") return render_strip_svg(problem, motion, workspace, settings.frames);
  return render_page_html(problem, trajectory, stats, motion, workspace, check_trajectory(problem, trajectory));
}

}  // namespace kinoatlas
