#include "kolsky/pipelines/stage.h"

namespace kolsky::pipelines {

const char* stage_termination_name(StageTermination termination) {
  switch (termination) {
    case StageTermination::finished:
      return "finished";
    case StageTermination::interrupted:
      return "interrupted";
    case StageTermination::failed:
      return "failed";
  }
  return "failed";
}

}  // namespace kolsky::pipelines
