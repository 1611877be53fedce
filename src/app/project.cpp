#include "app/project.h"

#include <functional>

#include "core/cache/disk_cache.h"
#include "core/document/mode_registry.h"

#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>
#include <QUuid>

#include <filesystem>

namespace tl::app {

namespace fs = std::filesystem;

Expected<std::unique_ptr<Project>> Project::open(const QString& path) {
    auto doc = loadDocument(path.toStdString());
    if (!doc) return doc.error();
    std::unique_ptr<Project> p(new Project());
    p->m_path = QFileInfo(path).absoluteFilePath();
    p->m_mode = QString::fromStdString(doc->mode);
    p->m_root = doc->root;
    connect(&p->m_undo, &QUndoStack::cleanChanged, p.get(), [raw = p.get()] { emit raw->modifiedChanged(raw->isModified()); });
    return p;
}

std::unique_ptr<Project> Project::create(const QString& mode, const QString& inputPath, const QString& untitledId) {
    std::unique_ptr<Project> p(new Project());
    p->m_mode = mode;
    p->m_untitledId = untitledId.isEmpty() ? QUuid::createUuid().toString(QUuid::WithoutBraces).left(8) : untitledId;
    p->m_root = {{"timelight", kFormatVersion}, {"mode", mode.toStdString()}};
    p->m_root[nlohmann::json::json_pointer(p->inputPointer() + "/path")] = QFileInfo(inputPath).absoluteFilePath().toStdString();
    connect(&p->m_undo, &QUndoStack::cleanChanged, p.get(), [raw = p.get()] { emit raw->modifiedChanged(raw->isModified()); });
    return p;
}

Project::~Project() {
    // The undo stack's destructor reports a clean change; nobody is listening any more.
    disconnect(&m_undo, nullptr, this, nullptr);
}

QString Project::displayName() const { return m_path.isEmpty() ? "Untitled " + m_untitledId : QFileInfo(m_path).fileName(); }

LoadedDocument Project::loaded() const {
    LoadedDocument d;
    d.path = m_path.isEmpty() ? displayName().toStdString() : m_path.toStdString();
    // Untitled: a folder of its own, never the working directory (whose caches nobody would
    // find or remove). Its media paths are absolute (create, setValue), so the folder resolves
    // none of them.
    d.folder = fs::path((m_path.isEmpty() ? untitledDataFolder() : QFileInfo(m_path).absolutePath()).toStdString());
    d.mode = m_mode.toStdString();
    d.root = m_root;
    return d;
}

QString Project::untitledDataFolder() const {
    return m_untitledId.isEmpty() ? QString() : tl::app::untitledDataFolder(m_untitledId);
}

QString Project::resolve(const QString& mediaPath) const {
    if (mediaPath.isEmpty()) return {};
    return QString::fromStdString(loaded().resolve(mediaPath.toStdString()));
}

std::string Project::inputPointer() const {
    const ModeInfo* mode = findMode(m_mode.toStdString());
    return mode ? mode->inputPointer : std::string("/input");
}

QString Project::inputPath() const {
    auto p = value(inputPointer() + "/path");
    return p.is_string() ? resolve(QString::fromStdString(p.get<std::string>())) : QString();
}

ColorSpace Project::inputColorSpace() const {
    MediaRef ref;
    auto in = value(inputPointer());
    if (in.is_object() && readFields(in, ref, loaded().at(inputPointer())).ok()) return ref.effectiveColorSpace();
    return defaultColorSpaceForPath(inputPath().toStdString());
}

nlohmann::json Project::value(const std::string& pointer) const {
    nlohmann::json::json_pointer ptr(pointer);
    return m_root.contains(ptr) ? m_root.at(ptr) : nlohmann::json();
}

namespace {
/// Every string under a key "path" in `j` made absolute against the working directory.
void absoluteMediaPaths(nlohmann::json& j, bool underPath) {
    if (j.is_string()) {
        const QString p = QString::fromStdString(j.get<std::string>());
        if (underPath && !p.isEmpty() && QDir::isRelativePath(p))
            j = QDir::cleanPath(QDir::current().absoluteFilePath(p)).toStdString();
    } else if (j.is_array()) {
        for (auto& e : j) absoluteMediaPaths(e, underPath);
    } else if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) absoluteMediaPaths(*it, underPath || it.key() == "path");
    }
}
}  // namespace

void Project::setValue(const std::string& pointer, const nlohmann::json& v) {
    nlohmann::json::json_pointer ptr(pointer);
    if (v.is_null()) {
        if (m_root.contains(ptr)) {
            auto parent = ptr.parent_pointer();
            m_root.at(parent).erase(ptr.back());
        }
    } else if (m_path.isEmpty()) {
        // A relative path means "from the project's folder", and an untitled project has none:
        // resolved later (a recovery after a restart elsewhere) it would name another file.
        bool underPath = false;
        for (auto p = ptr; !p.empty(); p.pop_back()) underPath = underPath || p.back() == "path";
        nlohmann::json value = v;
        absoluteMediaPaths(value, underPath);
        m_root[ptr] = std::move(value);
    } else {
        m_root[ptr] = v;
    }
    ++m_changesSinceAutosave;
    emit changed(QString::fromStdString(pointer));
}

namespace {
nlohmann::json fieldsOf(const nlohmann::json& root) {
    nlohmann::json f = root;
    f.erase("timelight");
    f.erase("mode");
    return f;
}
}  // namespace

Status Project::save(const QString& path) {
    const QString target = QFileInfo(path).absoluteFilePath();
    const fs::path oldCache = documentCacheFolder(loaded());
    nlohmann::json root = m_root;
    if (target != m_path) {
        // Save As: keep every media path (each string under a key "path") pointing at the same
        // file from the new folder.
        std::function<void(nlohmann::json&)> rebase = [&](nlohmann::json& j) {
            if (j.is_array()) {
                for (auto& e : j) rebase(e);
            } else if (j.is_object()) {
                for (auto it = j.begin(); it != j.end(); ++it) {
                    if (it.key() == "path" && it->is_string() && !it->get<std::string>().empty()) {
                        const std::string abs = loaded().resolve(it->get<std::string>());
                        *it = relativeToProject(abs, target.toStdString());
                    } else {
                        rebase(*it);
                    }
                }
            }
        };
        rebase(root);
    }
    if (Status s = saveDocument(target.toStdString(), m_mode.toStdString(), fieldsOf(root)); !s) return s;
    removeAutosave();
    const bool renamed = target != m_path;
    // The derived data was made from the same document and media: the new name keeps it (a
    // capture prepared while untitled, or before a Save As, is not prepared again). Hard links,
    // so the old project keeps its own. Best effort: a cache can always be rebuilt.
    if (renamed) (void)shareCacheEntries(oldCache, projectCacheFolder(target.toStdString()));
    m_root = root;
    m_path = target;
    m_recovered = false;
    m_changesSinceAutosave = 0;
    m_undo.setClean();
    emit modifiedChanged(false);
    if (renamed) emit pathChanged(m_path);
    return {};
}

QString untitledAutosaveFolder() {
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/autosave";
}

QString untitledDataFolder(const QString& id) {
    return QStandardPaths::writableLocation(QStandardPaths::CacheLocation) + "/untitled/" + id;
}

QString Project::autosavePath() const {
    if (m_path.isEmpty()) return untitledAutosaveFolder() + "/untitled-" + m_untitledId + ".json";
    return m_path + ".autosave";
}

Status Project::autosave() {
    if (!isModified()) {  // undone back to the saved state: nothing to recover
        removeAutosave();
        return {};
    }
    if (m_changesSinceAutosave == 0 && QFileInfo::exists(autosavePath())) return {};
    const QString file = autosavePath();
    QDir().mkpath(QFileInfo(file).absolutePath());
    if (Status s = saveDocument(file.toStdString(), m_mode.toStdString(), fieldsOf(m_root)); !s) return s;
    m_changesSinceAutosave = 0;
    return {};
}

void Project::removeAutosave() { QFile::remove(autosavePath()); }

Status Project::recoverFrom(const QString& autosaveFile) {
    auto doc = loadDocument(autosaveFile.toStdString());
    if (!doc) return doc.error();
    m_root = doc->root;
    m_mode = QString::fromStdString(doc->mode);
    m_recovered = true;
    m_changesSinceAutosave = 1;
    emit changed(QString());
    emit modifiedChanged(true);
    return {};
}

}  // namespace tl::app
