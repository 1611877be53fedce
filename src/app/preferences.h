#pragma once
// The studio's preferences, kept with QSettings (on Linux ~/.config/timelight/timelight.conf):
// the frame cache's memory budget, whether renders may use the GPU, the default output formats
// and the autosave interval.
#include <QDialog>
#include <QString>

class QSpinBox;
class QCheckBox;
class QComboBox;

namespace tl::app {

struct Preferences {
    int cacheMiB = 1024;           // frame cache budget
    bool gpu = true;               // renders: --gpu auto (a real GPU when there is one) or none
    QString stillFormat = "exr";   // default extension of a still render
    QString movieFormat = "mp4";   // default extension of a movie render
    int autosaveSeconds = 60;      // 0: no autosave

    static Preferences load();
    void save() const;
    /// Apply what takes effect at once (the frame cache's budget).
    void apply() const;
    /// The --gpu choice renders started from the studio use.
    std::string gpuChoice() const { return gpu ? "auto" : "none"; }
};

class PreferencesDialog : public QDialog {
    Q_OBJECT
public:
    explicit PreferencesDialog(const Preferences& prefs, QWidget* parent = nullptr);
    Preferences preferences() const;

private:
    QSpinBox* m_cache;
    QCheckBox* m_gpu;
    QComboBox* m_still;
    QComboBox* m_movie;
    QSpinBox* m_autosave;
};

}  // namespace tl::app
