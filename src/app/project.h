#pragma once
// An open project in the studio: the document's JSON (the fields a mode's visitFields list
// reads), its file, its undo stack and its autosave sidecar. The studio changes the JSON only
// through QUndoCommands (commands/set_field.h) pushed on undoStack(); setValue() is what those
// commands call.
//
// Files: the project saves atomically (core/document: temporary file, fsync, rename). Its
// autosave is a sidecar beside it, "shot.json" → "shot.json.autosave" (the same folder, so the
// relative media paths still resolve); an untitled project autosaves to
// <data folder>/autosave/untitled-<id>.json. A clean close, a save or a discard removes it; one
// left behind means the studio did not close cleanly, and opening the project offers it back.
//
// Derived data (the engines' "NAME.cache" folders) goes where loaded() says, LoadedDocument::
// folder: the project file's folder, or for an untitled project a folder of its own in the user's
// cache, <cache folder>/untitled/<id>, which the window removes when the project closes. Saving
// under a new name takes the cache entries along (hard links where the file system allows).
// An untitled project has no folder of its own for relative media paths to mean anything: every
// media path set on it is stored absolute.
#include <QObject>
#include <QString>
#include <QUndoStack>

#include <nlohmann/json.hpp>

#include <memory>

#include "core/document/document.h"

namespace tl::app {

class Project : public QObject {
    Q_OBJECT
public:
    /// Open a project file (with the same checks `timelight render` makes).
    static Expected<std::unique_ptr<Project>> open(const QString& path);
    /// A new, untitled project of `mode` on an input (absolute path). `untitledId`: the id of an
    /// untitled project being recovered (its autosave and derived data keep their names); empty:
    /// a new one.
    static std::unique_ptr<Project> create(const QString& mode, const QString& inputPath, const QString& untitledId = {});
    ~Project() override;

    QString path() const { return m_path; }           // empty for an untitled project
    QString displayName() const;                      // file name, or "Untitled"
    QString mode() const { return m_mode; }
    const nlohmann::json& root() const { return m_root; }  // the whole document
    /// The document as a render reads it: folder set for relative paths and derived data (the
    /// file's folder; untitled: untitledDataFolder()).
    LoadedDocument loaded() const;
    /// The folder an untitled project keeps its derived data in (<cache folder>/untitled/<id>),
    /// also after its first save until it closes (a render may still be writing there); empty for
    /// a project opened from a file.
    QString untitledDataFolder() const;
    /// A media path of the document made absolute ("" stays "").
    QString resolve(const QString& mediaPath) const;
    /// Where the mode keeps its main input MediaRef ("/input", "/photo", ...: ModeInfo::inputPointer).
    std::string inputPointer() const;
    /// The input MediaRef's path, resolved, and its colour space (by the tag or the extension).
    QString inputPath() const;
    ColorSpace inputColorSpace() const;

    QUndoStack* undoStack() { return &m_undo; }
    bool isModified() const { return !m_undo.isClean() || m_recovered; }

    /// The value at a JSON pointer ("/window", "/input/path"); null when absent.
    nlohmann::json value(const std::string& pointer) const;
    /// Set the value at a JSON pointer and emit changed(); for undo commands. On an untitled
    /// project every string under a key "path" (a media file, ModeInfo::inputPointer) is stored
    /// absolute, resolved against the working directory now.
    void setValue(const std::string& pointer, const nlohmann::json& v);

    /// Save to `path` (Save As when it differs: every media path is re-expressed relative to the
    /// new folder, and the cache entries join the new name's cache folder). Atomic; marks the
    /// undo stack clean and removes the autosave sidecar.
    Status save(const QString& path);

    QString autosavePath() const;
    /// Write the autosave sidecar (atomically) when the document changed since the last one.
    Status autosave();
    void removeAutosave();
    /// Replace the document by a recovered autosave's content; it counts as modified.
    Status recoverFrom(const QString& autosaveFile);

signals:
    void changed(const QString& pointer);
    void modifiedChanged(bool modified);
    void pathChanged(const QString& path);

private:
    Project() = default;
    QString m_path;
    QString m_mode;
    QString m_untitledId;
    nlohmann::json m_root;
    QUndoStack m_undo;
    bool m_recovered = false;
    int m_changesSinceAutosave = 0;
};

/// Where untitled projects autosave: <QStandardPaths::AppDataLocation>/autosave.
QString untitledAutosaveFolder();
/// Where the untitled project `id` keeps its derived data: <QStandardPaths::CacheLocation>/untitled/<id>.
QString untitledDataFolder(const QString& id);

}  // namespace tl::app
