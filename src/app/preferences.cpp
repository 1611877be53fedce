#include "app/preferences.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QSettings>
#include <QSpinBox>
#include <QVBoxLayout>

#include "core/cache/frame_cache.h"

namespace tl::app {

Preferences Preferences::load() {
    QSettings s;
    Preferences p;
    p.cacheMiB = s.value("cache/budget_mib", int(FrameCache::defaultBudget() >> 20)).toInt();
    p.gpu = s.value("render/gpu", true).toBool();
    p.stillFormat = s.value("render/still_format", "exr").toString();
    p.movieFormat = s.value("render/movie_format", "mp4").toString();
    p.autosaveSeconds = s.value("autosave/interval_s", 60).toInt();
    return p;
}

void Preferences::save() const {
    QSettings s;
    s.setValue("cache/budget_mib", cacheMiB);
    s.setValue("render/gpu", gpu);
    s.setValue("render/still_format", stillFormat);
    s.setValue("render/movie_format", movieFormat);
    s.setValue("autosave/interval_s", autosaveSeconds);
}

void Preferences::apply() const {
    FrameCache::global().setBudget(static_cast<std::size_t>(std::max(cacheMiB, 16)) << 20);
}

PreferencesDialog::PreferencesDialog(const Preferences& prefs, QWidget* parent) : QDialog(parent) {
    setWindowTitle("Preferences");
    auto* form = new QFormLayout;
    m_cache = new QSpinBox;
    m_cache->setRange(16, 1 << 20);
    m_cache->setSuffix(" MiB");
    m_cache->setValue(prefs.cacheMiB);
    m_cache->setToolTip("Memory the frame cache may hold: decoded frames for scrubbing and renders.");
    form->addRow("Frame cache budget", m_cache);
    m_gpu = new QCheckBox("Render on the GPU when a hardware one is available");
    m_gpu->setChecked(prefs.gpu);
    m_gpu->setToolTip("Off: renders always take the CPU path. The viewer always draws through OpenGL.");
    form->addRow("GPU", m_gpu);
    m_still = new QComboBox;
    m_still->addItems({"exr", "png", "tif", "jpg"});
    m_still->setCurrentText(prefs.stillFormat);
    form->addRow("Still output", m_still);
    m_movie = new QComboBox;
    m_movie->addItems({"mp4", "mov", "mkv"});
    m_movie->setItemData(0, "H.264", Qt::ToolTipRole);
    m_movie->setItemData(1, "ProRes 422 HQ", Qt::ToolTipRole);
    m_movie->setItemData(2, "FFV1 (lossless)", Qt::ToolTipRole);
    m_movie->setCurrentText(prefs.movieFormat);
    form->addRow("Movie output", m_movie);
    m_autosave = new QSpinBox;
    m_autosave->setRange(0, 3600);
    m_autosave->setSuffix(" s");
    m_autosave->setSpecialValueText("off");
    m_autosave->setValue(prefs.autosaveSeconds);
    form->addRow("Autosave every", m_autosave);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(buttons);
}

Preferences PreferencesDialog::preferences() const {
    Preferences p;
    p.cacheMiB = m_cache->value();
    p.gpu = m_gpu->isChecked();
    p.stillFormat = m_still->currentText();
    p.movieFormat = m_movie->currentText();
    p.autosaveSeconds = m_autosave->value();
    return p;
}

}  // namespace tl::app
