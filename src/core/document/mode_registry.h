#pragma once
// Modes register themselves here (a static ModeRegistrar in the mode's render.cpp), so the
// command line dispatches `render` on a document's "mode" and `demo` over every mode without
// knowing any of them. Each entry renders a loaded document to an output path and can write its
// demo projects into a folder.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/document/document.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl {

/// An inclusive range of output frame numbers (--frames A-B).
struct FrameRange {
    int first = 0;
    int last = 0;
    bool contains(int f) const { return f >= first && f <= last; }
};

struct RenderOptions {
    std::optional<FrameRange> frames;  // output frames; ignored for stills
    std::string gpu = "auto";          // auto | osmesa | none (gpu::parseGpuChoice)
    bool noPrepare = false;            // a missing preparation step is an error, not run
    bool quiet = false;
    /// A proxy render for a quick first look: the output is the full render's size times this
    /// (each side rounded, at least 1 px), made on the mode's reduced-size path. Only a mode
    /// whose ModeInfo::proxyScale is set honours it; the command line always renders at 1.
    double scale = 1.0;
};

struct RenderJob {
    const LoadedDocument& document;
    std::string output;
    RenderOptions options;
};

/// A demo project a mode wrote, and the output file name (inside the demo folder) to render it to.
struct DemoProject {
    std::string project;
    std::string output;
};

/// A command a mode adds to the command line: `timelight MODE NAME ARGS...` (e.g.
/// `timelight lightpaint prepare VIDEO -o DIR`). `run` gets the arguments after NAME; a usage
/// error is Error::usage (exit 2), "--help" is handled by the command line from `help`.
struct ModeCommand {
    std::string name;      // "prepare"
    std::string synopsis;  // "VIDEO... -o CAPTURE_DIR [--ambient-frames N]" for the help list
    std::string help;      // the full text of `timelight MODE NAME --help`
    std::function<Status(const std::vector<std::string>& args, Progress&)> run;
};

/// An incremental preview of a still (light painting's strokes): an object the studio keeps
/// across edits, whose update() renders the document from what changed since its last update —
/// the same image `timelight render` writes for that document, to float rounding. Used on one
/// thread at a time.
class IncrementalPreview {
public:
    virtual ~IncrementalPreview() = default;
    /// The document's still, linear float RGB(A). Errors as the mode's render gives them.
    virtual Expected<Image> update(const LoadedDocument& doc, const RenderOptions& options, Progress& progress) = 0;
    /// What the last update did, for the studio's label and tests ("2 strokes added", "rebuilt").
    virtual std::string lastUpdate() const = 0;
};

struct ModeInfo {
    std::string name;     // the document's "mode"
    std::string summary;  // one line for --help
    std::function<Status(const RenderJob&, Progress&)> render;
    /// Write this mode's demo inputs and projects into `folder`; returns what to render.
    std::function<Expected<std::vector<DemoProject>>(const std::filesystem::path& folder, Progress&)> makeDemo;
    std::vector<ModeCommand> commands;  // mode-specific commands, if any
    /// Where the document names its main input media (a MediaRef: {"path", "color_space"}), for
    /// the studio's input view. Every string under a key "path" in a document is a file relative
    /// to the project (the studio rewrites them all on Save As).
    std::string inputPointer = "/input";
    /// The document's fields for editors (core/document/schema.h): kind, default, range, description.
    std::function<nlohmann::json()> schema;
    /// True when the document renders one still (a photo's blur, a painting without animation),
    /// so editors propose a still format and preview its still; unset: the mode renders clips.
    std::function<bool(const LoadedDocument&)> stillOutput;
    /// The studio's first, quick preview after an edit renders at this scale (RenderOptions::
    /// scale), then the full size replaces it; 0: the mode has no proxy path (full size at once).
    double proxyScale = 0.0;
    /// Set when the mode updates a still preview incrementally (IncrementalPreview) instead of
    /// rendering it again; the studio uses it for documents with a still output.
    std::function<std::unique_ptr<IncrementalPreview>()> incrementalPreview;
};

void registerMode(ModeInfo mode);
const ModeInfo* findMode(const std::string& name);
std::vector<const ModeInfo*> registeredModes();  // sorted by name

struct ModeRegistrar {
    explicit ModeRegistrar(ModeInfo mode) { registerMode(std::move(mode)); }
};

/// The output frames a render writes, of `outputCount`: `stillFrame` alone for a still output,
/// else all of them or the --frames chunk (clamped to the end). A still frame out of range is an
/// error on /still_frame (or on `stillPointer`), a chunk that starts past the end a usage error.
Expected<FrameRange> outputFrameRange(const RenderJob& job, bool stillOutput, int outputCount, int stillFrame,
                                      const std::string& stillPointer = "/still_frame");

/// An error when writing `output` (a still, a movie or a sequence pattern) would replace a file
/// the document reads: the project file, a file any "path" in it names (every existing frame of
/// a sequence pattern) or a file inside a folder a "bundle" names. Files are compared by identity
/// (device and inode), so another spelling, a symbolic link or a hard link is caught too. The
/// message names the output, the input and the JSON pointer that names it.
Status checkOutputSparesInputs(const LoadedDocument& doc, const std::string& output);

/// Parse "A-B" (or "A") into a range; nullopt when malformed or B < A.
std::optional<FrameRange> parseFrameRange(const std::string& text);

}  // namespace tl
