#include "app/modes.h"

#include "app/editing/edit_model.h"

#include <QFileInfo>

#include "core/io/frame_source.h"
#include "core/io/image_io.h"

namespace tl::app {

const std::vector<StudioMode>& studioModes() {
    static const std::vector<StudioMode> modes = {
        {"lightpaint", "Light painting", ":/timelight/icons/lightpaint.svg", true,
         "Relight a light-painting capture: draw light strokes over a video of a moving light."},
        {"motionblur", "Motion blur", ":/timelight/icons/motionblur.svg", false,
         "Give a still photo plausible motion blur: segment objects, draw their motion."},
        {"shutter", "Shutter", ":/timelight/icons/shutter.svg", true,
         "Design shutter functions over a high-frame-rate clip; mix projects open here."},
        {"retime", "Retime", ":/timelight/icons/retime.svg", true,
         "Change one object's timing in footage: box it, fix its mask, keyframe its time map."},
    };
    return modes;
}

const StudioMode* studioMode(const QString& id) {
    for (const StudioMode& m : studioModes())
        if (m.id == id) return &m;
    return nullptr;
}

QString pageForDocumentMode(const QString& documentMode) {
    if (documentMode == "mix") return "shutter";
    if (const editing::EditorSpec* spec = editing::editorSpec(documentMode); spec && !spec->page.isEmpty()) return spec->page;
    return studioMode(documentMode) ? documentMode : QString();
}

bool isStillMedia(const QString& path) {
    const std::string p = path.toStdString();
    if (isMoviePath(p)) return false;
    if (p.find('%') != std::string::npos || p.find('#') != std::string::npos) return false;
    return isStillImagePath(p);
}

bool isProjectPath(const QString& path) { return QFileInfo(path).suffix().toLower() == "json"; }

QStringList modesForMedia(const QString& path) {
    if (isStillMedia(path)) return {"motionblur"};
    return {"lightpaint", "shutter", "retime"};
}

}  // namespace tl::app
