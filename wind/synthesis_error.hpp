#pragma once
// The error type shared by the synthesis family (synthesis, lowband, field, taylor, stream).
// Every fallible entry point returns Expected<T, SynthesisError>; nothing here throws.

#include <string>

namespace windlog::wind {

enum class SynthesisErrc {
  kInvalidLength,    // a sample count, point count or block size is out of range
  kInvalidTimeStep,  // dt_s <= 0 or not finite
  kInvalidModel,     // a SpectrumModel with mean speed, height or u* out of range
  kInvalidSigma,     // a target sigma < 0 or not finite, or a model with no in-band variance
  kInvalidCutoff,    // a low-band cut-off <= 0, above Nyquist, or a bad band
  kSizeMismatch,     // an output span whose size does not match the request
};

struct SynthesisError {
  SynthesisErrc code = SynthesisErrc::kInvalidLength;
  std::string message;  // names the offending argument and its value
};

}  // namespace windlog::wind
