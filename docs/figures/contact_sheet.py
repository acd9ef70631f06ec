# Assembles docs/figures/contact_sheet.png from the frames `roughscan render` wrote into
# /tmp/sheet/<case>/ (commands in docs/simulator.md, "Contact sheet").
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt, matplotlib.image as mpimg
d = "/tmp/sheet"
tiles = [("smooth", "smooth, shade, 1 mW"), ("dirt", "dirt, shade, 1 mW"),
         ("grass", "grass, shade, 1 mW"), ("mulch", "mulch, shade, 1 mW"),
         ("gravel", "gravel, shade, 1 mW"), ("coarse_gravel", "coarse gravel, shade, 1 mW"),
         ("rough_paper", "rough paper, shade, 1 mW"), ("sun_1mw", "dirt, full sun, 1 mW"),
         ("sun_50mw", "dirt, full sun, 50 mW"), ("sun_200mw", "dirt, full sun, 200 mW"),
         ("sun_5mw_bandpass", "dirt, full sun, 5 mW, 10 nm band-pass")]
fig, axes = plt.subplots(3, 4, figsize=(16, 9.6))
for ax in axes.flat: ax.axis("off")
for ax, (name, title) in zip(axes.flat, tiles):
    ax.imshow(mpimg.imread(f"{d}/{name}/frame_000000.png"))
    ax.set_title(title, fontsize=11)
fig.tight_layout()
fig.savefig("docs/figures/contact_sheet.png", dpi=80)
