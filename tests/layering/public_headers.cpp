// The control probe: every library's public headers reach a consumer of the pipeline.
#include "archive/archive.hpp"
#include "codec/decoder.hpp"
#include "mocap/fk.hpp"
#include "pipeline/database_job.hpp"

int layering_public_headers() { return mocapz::codec::CodecSettings{}.clip_frames; }
