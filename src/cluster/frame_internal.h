// Shared by the single-process and the MPI frame loops; not part of the public API.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "cluster/frame.h"
#include "cluster/journal.h"

namespace rowtrace {

// Opens the journal named by options.checkpoint (none when empty): fresh, or for a resume,
// in which case the rows it holds are copied into `pixels` (whose linear rows must be
// allocated), whole bands marked linear, and into `origins` (when not empty). `todo` gets
// the bands still to render, in order; `resumed_rows` how many rows were journalled.
// Throws UsageError on a missing or mismatched journal.
std::unique_ptr<Journal> OpenCheckpoint(const Interpolator& bands, const RunOptions& options,
                                        FramePixels* pixels, std::vector<PixelOrigin>* origins,
                                        std::vector<int>* todo, int* resumed_rows);

// The frame's storage in `forms` (BandForm bits), and what is kept beside it: the
// traced-pixel map when origins are tracked, each band's time and bytes when profiled.
void PrepareFrameResult(const Interpolator& bands, const RunOptions& options, uint8_t forms,
                        FrameResult* result);

// The forms the root keeps its own bands in: the options' choice, and linear rows
// whenever a journal is written from them.
uint8_t KeptForm(const RunOptions& options);

}  // namespace rowtrace
