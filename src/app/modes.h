#pragma once
// The studio's pages: the four editor modes of DESIGN.md, which document modes each page opens,
// and which pages a bare photo or clip fits. A mix project (the foundation's temporal mix, a box
// shutter) opens on the shutter page.
#include <QString>
#include <QStringList>

#include <vector>

namespace tl::app {

struct StudioMode {
    QString id;        // page id, and the "mode" its new documents get
    QString title;     // "Light painting"
    QString icon;      // resource path of its SVG icon
    bool video;        // works on clips (has a timeline) rather than one photo
    QString summary;   // one line for the page's empty state
};

const std::vector<StudioMode>& studioModes();
const StudioMode* studioMode(const QString& id);

/// The page a document of `documentMode` opens on ("mix" → "shutter"); empty when none does.
QString pageForDocumentMode(const QString& documentMode);

/// True for a still image path (.png .jpg .tif .exr .hdr ...), false for a movie or a sequence pattern.
bool isStillMedia(const QString& path);
/// True for a path timelight reads as a project (.json).
bool isProjectPath(const QString& path);
/// The pages a bare photo or clip fits: a photo → motion blur; a clip → light painting, shutter, retime.
QStringList modesForMedia(const QString& path);

}  // namespace tl::app
